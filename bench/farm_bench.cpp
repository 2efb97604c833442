// Per-frame overhead of a batch render of an animated shot, before and after reuse across
// frames: for each frame, the time to build the renderable scene (reading cages, refining
// and dicing subdivision surfaces, limit evaluation at every motion step, BVHs) without a
// SceneCache (every frame from scratch) and with one (what did not change is reused), the
// time to write the frame's EXR and PNG preview, and the frame's render time; the overhead
// is (build + write) / render. Same process, same frames, so the ratios compare.
//
//   bench_farm [SHOT] [--frames N] [--res WxH] [--spp N] [--threads N] [--warm-only]
//   (default: examples/07_farm_demo/shot.json, its first 6 frames at its own settings)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "src/io/color.h"
#include "src/io/exr_output.h"
#include "src/io/image_input.h"
#include "src/render/renderer.h"
#include "src/render/scene_cache.h"
#include "src/scene/shot.h"

using namespace dermis;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Mode {
  double build = 0, write = 0, render = 0;
  size_t refinements = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string shot_path = "examples/07_farm_demo/shot.json";
  int frames = 6, threads = 0, spp = 0, w = 0, h = 0;
  bool cold_builds = true;  // --warm-only: skip the builds without reuse (for profiling)
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--frames")
      frames = std::max(2, std::atoi(next()));
    else if (a == "--threads")
      threads = std::atoi(next());
    else if (a == "--spp")
      spp = std::atoi(next());
    else if (a == "--warm-only")
      cold_builds = false;
    else if (a == "--res")
      std::sscanf(next(), "%dx%d", &w, &h);
    else
      shot_path = a;
  }
  Shot shot = load_shot(shot_path);
  if (spp > 0) shot.render.spp = spp;
  if (w > 0 && h > 0) shot.render.width = w, shot.render.height = h;
  const int first = shot.render.frame_start;
  DisplayTransform display(shot.color, shot.path);
  auto load = [](const std::string& p) { return read_image(p); };
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("dermis_bench_farm_" + std::to_string(::getpid()));

  Mode before, after;
  SceneCache cache;
  for (int f = first; f < first + frames; ++f) {
    // Without reuse: the scene from scratch, as every frame was built before SceneCache.
    Clock::time_point t0 = Clock::now();
    if (cold_builds) build_render_scene(shot, f, load, nullptr).reset();
    before.build += seconds_since(t0);
    // With reuse.
    const size_t refined = cache.meshes().refinements();
    t0 = Clock::now();
    auto scene = build_render_scene(shot, f, load, &cache);
    after.build += seconds_since(t0);
    after.refinements += cache.meshes().refinements() - refined;
    FrameOptions fo;
    fo.frame = f;
    fo.threads = threads;
    FrameStats st;
    Image img = render_frame(*scene, fo, &st);
    after.render += st.seconds;
    t0 = Clock::now();
    ExrMetadata md;
    write_exr((out / ("f." + std::to_string(f) + ".exr")).string(), img, md);
    write_display_png((out / ("f." + std::to_string(f) + ".png")).string(), img, display);
    after.write += seconds_since(t0);
    std::fprintf(stderr, ".");
  }
  std::fprintf(stderr, "\n");
  std::filesystem::remove_all(out);
  before.render = after.render, before.write = after.write;
  // A cold build refines every subdivided object once per frame.
  size_t subdivided = 0;
  for (const ObjectDesc& o : shot.objects) subdivided += o.subdiv ? 1 : 0;
  before.refinements = subdivided * size_t(frames);

  const double n = frames;
  std::printf("bench_farm: %s, %dx%d, %d spp, frames %d-%d, %s threads\n", shot_path.c_str(), shot.render.width,
              shot.render.height, shot.render.spp, first, first + frames - 1,
              threads ? std::to_string(threads).c_str() : "all");
  std::printf("%-22s %14s %14s %14s %16s %12s\n", "", "build s/frame", "write s/frame", "render s/frame",
              "overhead/render", "refinements");
  for (auto [name, m] : {std::pair<const char*, const Mode&>{"before (no reuse)", before},
                         std::pair<const char*, const Mode&>{"after (SceneCache)", after}})
    std::printf("%-22s %14.4f %14.4f %14.4f %15.1f%% %12zu\n", name, m.build / n, m.write / n, m.render / n,
                100.0 * (m.build + m.write) / m.render, m.refinements);
  std::printf("build time ratio before/after: %.1fx\n", before.build / std::max(after.build, 1e-9));
  return 0;
}
