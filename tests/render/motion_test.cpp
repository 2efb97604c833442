// Motion blur: shutter coverage of a moving square against its analytic box-filtered
// coverage, quaternion rotation blur that keeps the object's size, open shutter without
// motion equal to a closed shutter, deformation through mesh sequences at the ray's time,
// motion vectors, and the errors of bad sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "src/core/error.h"
#include "src/render/motion.h"
#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace fs = std::filesystem;

namespace dermis {
namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dermis_motion_" + name);
  fs::create_directories(d);
  return d;
}

/// A square [-h, h]^2 in the plane z = z0, facing +z.
std::string write_square(const fs::path& path, float h, float z0 = 0, int extra_vertices = 0) {
  std::ofstream f(path);
  f << "v " << -h << " " << -h << " " << z0 << "\nv " << h << " " << -h << " " << z0 << "\nv " << h << " " << h << " "
    << z0 << "\nv " << -h << " " << h << " " << z0 << "\n";
  for (int i = 0; i < extra_vertices; ++i) f << "v 0 0 " << z0 << "\n";
  f << "f 1 2 3 4\n";
  return path.string();
}

/// Camera on +z at distance 10 looking at the origin, 64x16 pixels, 20 degree vertical fov.
Shot base_shot(int w = 64, int h = 16) {
  Shot shot;
  shot.render.width = w;
  shot.render.height = h;
  shot.render.spp = 64;
  shot.render.max_depth = 1;
  shot.render.filter = PixelFilter::Box;
  shot.render.filter_width = 1;
  shot.camera.fov_degrees = 20;
  shot.camera.camera_to_world = Transform::look_at({0, 0, 10}, {0, 0, 0}, {0, 1, 0});
  shot.materials.push_back(MaterialDesc{});
  return shot;
}

/// World units per pixel on the plane z = 0.
float units_per_pixel(const Shot& s) {
  return 2 * 10 * std::tan(s.camera.fov_degrees * kPi / 360) / float(s.render.height);
}

ObjectDesc moving_square(const std::string& mesh, float x0, float x1, float t0, float t1) {
  ObjectDesc o;
  o.name = "square";
  o.mesh = mesh;
  Trs a, b;
  a.translate = {x0, 0, 0};
  b.translate = {x1, 0, 0};
  o.keys = {{t0, a}, {t1, b}};
  return o;
}

auto no_images = [](const std::string&) -> Image { throw std::runtime_error("no images"); };

TEST(MotionBlur, TranslatingSquareCoverageMatchesTheAnalyticBoxFilteredCoverage) {
  Shot shot = base_shot();
  float h = 1.0f;
  std::string sq = write_square(temp_dir("cov") / "square.obj", h);
  // Over the shutter [0, 1] of frame 1 the square moves from x = -4 to x = +4.
  shot.camera.shutter_open = 0;
  shot.camera.shutter_close = 1;
  shot.objects.push_back(moving_square(sq, -4, 4, 1, 2));
  auto scene = build_render_scene(shot, 1, no_images);
  Image img = render_frame(*scene, {});
  float upp = units_per_pixel(shot);
  // Fraction of the shutter during which world x lies in the square.
  auto covered = [&](double x) {
    double lo = std::max(0.0, (x - h + 4) / 8.0), hi = std::min(1.0, (x + h + 4) / 8.0);
    return std::max(0.0, hi - lo);
  };
  test::MeanVar diff;
  double rms = 0;
  int n = 0;
  for (int y = 5; y < 11; ++y)  // rows fully inside the square's height (+-1 unit = +-4.5 px)
    for (int x = 0; x < shot.render.width; ++x) {
      // Box filter of one pixel: average the coverage over the pixel's footprint.
      double x0 = (x - shot.render.width / 2.0) * upp, expect = 0;
      for (int k = 0; k < 200; ++k) expect += covered(x0 + (k + 0.5) / 200 * upp) / 200;
      double d = img.pixel(x, y)[3] - expect;
      diff.add(d);
      rms += d * d;
      ++n;
    }
  EXPECT_NEAR(diff.mean, 0, 4 * diff.std_error());
  // Per pixel, the error must stay within what a 64-sample Bernoulli estimate allows.
  EXPECT_LT(std::sqrt(rms / n), std::sqrt(0.25 / shot.render.spp));
  // A render without blur is a hard-edged square: the test would see the difference.
  Shot sharp = shot;
  sharp.camera.shutter_close = 0;
  Image s = render_frame(*build_render_scene(sharp, 1, no_images), {});
  test::MeanVar sd;
  for (int x = 0; x < shot.render.width; ++x) sd.add(s.pixel(x, 8)[3] - img.pixel(x, 8)[3]);
  EXPECT_GT(std::abs(sd.mean) + std::sqrt(sd.variance()), 0.1);
}

TEST(MotionBlur, SpinningCubeDoesNotShrinkMidShutter) {
  // Geometry with two rotation steps (0 and 90 degrees about the view axis), rays at the
  // interval's centre, against a static cube at 45 degrees: quaternion motion gives the
  // same silhouette; a linearly interpolated matrix would shrink it to 71 %.
  auto spinning = test::empty_scene(48, 48, 16, 30, {0, 0, 6});
  CameraDesc cam;
  cam.fov_degrees = 30;
  cam.camera_to_world = Transform::look_at({0, 0, 6}, {0, 0, 0}, {0, 1, 0});
  spinning->camera = std::make_unique<Camera>(cam, 48, 48, MotionInterval{0, 1}, false);
  int mat = test::add_material(*spinning, MaterialDesc{});
  TriangleMesh cube = test::icosphere(1, 0);  // placeholder replaced below
  cube.positions = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  cube.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                  2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
  Trs a, b;
  b.rotate = quat_from_axis_angle({0, 0, 1}, 90);
  test::set_material(*spinning, spinning->accel.add_instance(cube, {a, b}), mat);
  spinning->accel.commit();
  auto still = test::empty_scene(48, 48, 16, 30, {0, 0, 6});
  test::add_mesh(
      *still,
      [&] {
        TriangleMesh c = cube;
        c.transform(Transform::rotate(45, {0, 0, 1}));
        return c;
      }(),
      test::add_material(*still, MaterialDesc{}));
  still->accel.commit();
  Image ia = render_frame(*spinning, {}), ib = render_frame(*still, {});
  double ca = 0, cb = 0, maxd = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      ca += ia.pixel(x, y)[3];
      cb += ib.pixel(x, y)[3];
      maxd = std::max(maxd, double(std::abs(ia.pixel(x, y)[3] - ib.pixel(x, y)[3])));
    }
  EXPECT_GT(cb, 300);
  EXPECT_NEAR(ca / cb, 1.0, 0.01);
  // Same rays, same samples: differences are float round-off at silhouette samples.
  EXPECT_LE(maxd, 2.0 / 16);
}

TEST(MotionBlur, OpenShutterWithoutMotionEqualsClosedShutter) {
  Shot shot = base_shot();
  shot.objects.push_back({});
  shot.objects[0].name = "still";
  shot.objects[0].mesh = write_square(temp_dir("still") / "sq.obj", 1);
  Shot open = shot;
  open.camera.shutter_open = -0.25f;
  open.camera.shutter_close = 0.25f;
  Image a = render_frame(*build_render_scene(shot, 1, no_images), {});
  Image b = render_frame(*build_render_scene(open, 1, no_images), {});
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
}

TEST(MotionBlur, DeformingSequenceIsHitWhereItIsAtTheRayTime) {
  fs::path d = temp_dir("seq");
  write_square(d / "plane.0001.obj", 5, 0);
  write_square(d / "plane.0002.obj", 5, 2);
  write_square(d / "plane.0003.obj", 5, 2.5f);
  Shot shot = base_shot();
  shot.camera.shutter_open = 0;
  shot.camera.shutter_close = 1;  // frame 1: the interval [1, 2]
  ObjectDesc o;
  o.name = "plane";
  o.mesh = (d / "plane.####.obj").string();
  o.mesh_sequence = true;
  o.motion_samples = 5;
  shot.objects.push_back(o);
  auto scene = build_render_scene(shot, 1, no_images);
  for (float t : {0.0f, 0.3f, 0.5f, 0.9f, 1.0f}) {
    Ray r{{0.3f, -0.2f, 10}, {0, 0, -1}, 0, 1e9f, t};
    auto hit = scene->accel.intersect(r);
    ASSERT_TRUE(hit) << t;
    // Cage at absolute time 1 + t: z = 2 t between frames 1 and 2.
    EXPECT_NEAR(10 - hit->t, 2 * t, 1e-4) << t;
    EXPECT_NEAR(scene->accel.surface(*hit, r).p.z, 2 * t, 1e-4) << t;
  }
  // Frame 2 spans frames 2..3: z from 2 to 2.5.
  auto scene2 = build_render_scene(shot, 2, no_images);
  Ray r{{0, 0, 10}, {0, 0, -1}, 0, 1e9f, 0.5f};
  auto hit = scene2->accel.intersect(r);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(10 - hit->t, 2.25, 1e-4);
}

TEST(MotionBlur, SequenceTopologyChangeNamesBothFilesAndCounts) {
  fs::path d = temp_dir("topo");
  write_square(d / "s.0001.obj", 1, 0);
  write_square(d / "s.0002.obj", 1, 1, 3);
  Shot shot = base_shot();
  shot.camera.shutter_close = 0.5f;
  ObjectDesc o;
  o.name = "s";
  o.mesh = (d / "s.####.obj").string();
  o.mesh_sequence = true;
  shot.objects.push_back(o);
  try {
    build_render_scene(shot, 1, no_images);
    FAIL() << "no error";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("s.0001.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("s.0002.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("7 vertices"), std::string::npos) << m;
    EXPECT_NE(m.find("4 vertices"), std::string::npos) << m;
  }
}

TEST(MotionVectors, KnownTranslationToATenthOfAPixel) {
  Shot shot = base_shot(64, 32);
  shot.render.aovs = {"motion"};
  shot.render.spp = 4;
  std::string sq = write_square(temp_dir("mv") / "sq.obj", 2);
  float upp = units_per_pixel(shot);
  // 3 units per frame to the right and 1 down: (3, -1) / upp pixels per frame, +y up;
  // keys at frames -1 and 1 so that the motion is uniform around frame 0.
  ObjectDesc o = moving_square(sq, -3, 3, -1, 1);
  o.keys[0].value.translate.y = 1;
  o.keys[1].value.translate.y = -1;
  shot.objects.push_back(o);
  for (bool blur : {true, false}) {
    Shot s = shot;
    if (blur) s.camera.shutter_open = -0.25f, s.camera.shutter_close = 0.25f;
    Image img = render_frame(*build_render_scene(s, 0, no_images), {});
    int mx = img.channel_index("motion.X");
    ASSERT_GE(mx, 0);
    // The square's centre at the frame is at x = 0 (frame 0 key), seen at the image centre.
    const float* p = img.pixel(31, 15);
    EXPECT_NEAR(p[mx], 3 / upp, 0.1) << "blur " << blur;
    EXPECT_NEAR(p[mx + 1], -1 / upp, 0.1) << "blur " << blur;
    EXPECT_EQ(img.pixel(0, 0)[mx], 0.0f);  // background
  }
}

}  // namespace
}  // namespace dermis
