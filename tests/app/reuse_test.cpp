// Reuse across the frames of a shot (SceneCache): the second frame of a cage-sequence shot
// does not refine its topology again (counted), and every frame's pixels equal those of
// the frame rendered alone, from scratch; what must be rebuilt is (changed tags, adaptive
// dicing of a moving object).
#include <gtest/gtest.h>

#include <cstring>

#include "src/io/exr_output.h"
#include "src/io/image_input.h"
#include "src/render/renderer.h"
#include "src/render/scene_cache.h"
#include "src/scene/shot.h"
#include "tests/app/cli_util.h"

namespace dermis {
namespace {

using namespace test;

Image render(const Shot& shot, int frame, SceneCache* cache) {
  auto scene = build_render_scene(
      shot, frame, [](const std::string& p) { return read_image(p); }, cache);
  FrameOptions fo;
  fo.frame = frame;
  fo.threads = 2;
  return render_frame(*scene, fo);
}

bool identical(const Image& a, const Image& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

Shot demo(int spp = 2) {
  Shot shot = load_shot(demo_shot());
  shot.render.width = 40;
  shot.render.height = 24;
  shot.render.spp = spp;
  return shot;
}

TEST(SceneReuse, CageSequenceRefinesOnceAndFramesEqualFramesRenderedAlone) {
  Shot shot = demo();
  size_t subdivided = 0;
  for (const ObjectDesc& o : shot.objects) subdivided += o.subdiv ? 1 : 0;
  ASSERT_GE(subdivided, 3u);  // the blob sequence, the keyed pawn, the static bar
  SceneCache cache;
  std::vector<Image> batch;
  for (int f = 1; f <= 3; ++f) {
    batch.push_back(render(shot, f, &cache));
    // Each object refined on the first frame only.
    EXPECT_EQ(cache.meshes().refinements(), subdivided) << "after frame " << f;
  }
  for (int f = 1; f <= 3; ++f) {
    SceneCache alone;
    Image ref = render(shot, f, &alone);
    EXPECT_TRUE(identical(batch[size_t(f - 1)], ref)) << "frame " << f;
    EXPECT_TRUE(identical(ref, render(shot, f, nullptr))) << "frame " << f << " without a cache";
  }
  // Frames in another order from the same cache: still the same pixels.
  EXPECT_TRUE(identical(render(shot, 2, &cache), batch[1]));
  EXPECT_EQ(cache.meshes().refinements(), subdivided);
}

TEST(SceneReuse, FilesOfPastFramesAreDropped) {
  Shot shot = demo(1);
  shot.render.width = 8, shot.render.height = 8;
  SceneCache cache;
  render(shot, 1, &cache);
  const size_t held = cache.meshes().files_held();
  for (int f = 2; f <= 10; ++f) render(shot, f, &cache);
  // Ten frames touch twelve files of the cage sequence (f - 1 to f + 1 for a shutter of
  // f +- 0.25); only those of the last frames are kept, with the static meshes.
  EXPECT_GT(cache.meshes().files_read(), held + 8);
  EXPECT_LE(cache.meshes().files_held(), held + 3);
}

TEST(SceneReuse, ChangedTagsOrMovingAdaptiveObjectsAreRefinedAgain) {
  Scratch s("reuse_tags");
  std::string path = cage_sequence_shot(s.path(), 1, 4);
  // Frame 3 has a crease that frames 1, 2 and 4 do not: a different topology to refine.
  write_file(s / "cube.0003.obj", cube_cage(0.65f, 0.3f, "t crease 2/1/0 0 1 2\n"));
  Shot shot = load_shot(path);
  SceneCache cache;
  render(shot, 1, &cache);
  render(shot, 2, &cache);
  EXPECT_EQ(cache.meshes().refinements(), 1u);
  Image with_crease = render(shot, 3, &cache);
  EXPECT_EQ(cache.meshes().refinements(), 2u);
  SceneCache alone;
  EXPECT_TRUE(identical(with_crease, render(shot, 3, &alone)));

  // Adaptive dicing of a moving object depends on the frame: rebuilt every frame.
  Shot adaptive = load_shot(demo_shot());
  adaptive.render.width = 32, adaptive.render.height = 18, adaptive.render.spp = 1;
  for (ObjectDesc& o : adaptive.objects)
    if (o.name == "jade_pawn") o.subdiv->level.reset(), o.subdiv->max_edge_pixels = 4.0f, o.subdiv->max_level = 3;
  SceneCache c2;
  render(adaptive, 1, &c2);
  const size_t after_first = c2.meshes().refinements();
  render(adaptive, 2, &c2);
  EXPECT_EQ(c2.meshes().refinements(), after_first + 1);
}

TEST(SceneReuse, EnvironmentMapsAreLoadedOnce) {
  Scratch s("reuse_env");
  // A tiny lat-long map written through the renderer's own EXR path.
  std::string path = cage_sequence_shot(s.path(), 1, 4);
  Shot shot = load_shot(path);
  Image map(8, 4, {"R", "G", "B"});
  for (float& v : map.pixels) v = 0.5f;
  LightDesc env;
  env.type = LightType::Environment;
  env.map = s / "env.exr";
  {
    ExrMetadata md;
    write_exr(env.map, map, md);
  }
  shot.lights = {env};
  SceneCache cache;
  for (int f = 1; f <= 3; ++f) render(shot, f, &cache);
  EXPECT_EQ(cache.images_loaded(), 1u);
}

}  // namespace
}  // namespace dermis
