// Adaptive sampling (render.noise_threshold): pixels stop once their estimated relative error
// is below the threshold, deterministically at any thread count; the noisy parts of an image
// get the samples; the mean stays right; a threshold of 0 changes nothing.
#include <gtest/gtest.h>

#include <cstring>

#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

/// A grey sphere in a uniform environment (the furnace: the sphere returns its albedo) in
/// front of the environment itself (no noise at all).
std::unique_ptr<RenderScene> furnace(float threshold, int spp, uint64_t seed = 3) {
  auto s = test::empty_scene(32, 32, spp);
  s->settings.seed = seed;
  s->settings.noise_threshold = threshold;
  s->settings.min_spp = 8;
  s->settings.aovs = {"samples"};
  MaterialDesc m;
  m.albedo = Rgb(0.5f);
  test::add_mesh(*s, test::icosphere(0.9f, 3), test::add_material(*s, m));
  s->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s, env);
  return s;
}

TEST(Adaptive, SamplesGoWhereTheNoiseIsAndTheMeanStaysRight) {
  auto s = furnace(0.02f, 256);
  FrameStats st;
  Image img = render_frame(*s, {}, &st);
  int n = img.channel_index("samples");
  ASSERT_GE(n, 0);
  test::MeanVar sphere, background;
  double sphere_samples = 0;
  int sphere_pixels = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float* p = img.pixel(x, y);
      bool near_sphere = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int u = std::clamp(x + dx, 0, img.width - 1), v = std::clamp(y + dy, 0, img.height - 1);
          near_sphere = near_sphere || img.pixel(u, v)[3] > 0;
        }
      if (p[3] == 0) {
        // The environment has no variance: away from the sphere it stops at the first check.
        if (!near_sphere) {
          EXPECT_EQ(p[n], 8.0f) << x << "," << y;
        }
        background.add(p[1]);
      } else if (p[3] == 1) {
        sphere.add(p[1]);
        sphere_samples += p[n];
        ++sphere_pixels;
        EXPECT_LE(p[n], 256.0f);
      }
    }
  ASSERT_GT(sphere_pixels, 200);
  EXPECT_GT(sphere_samples / sphere_pixels, 16) << "the noisy sphere got no more samples";
  EXPECT_LT(st.camera_rays, uint64_t(img.width * img.height) * 256) << "nothing stopped early";
  EXPECT_NEAR(background.mean, 1.0, 1e-6);
  EXPECT_NEAR(sphere.mean, 0.5, 4 * sphere.std_error());
  // Where it stopped, the estimated error is near the threshold: the per-pixel spread of the
  // sphere (two seeds) is about 2 % of 0.5 or less, not the 8-sample noise.
  Image other = render_frame(*furnace(0.02f, 256, 4), {});
  auto d = test::channel_difference(img, other, 1, true);
  EXPECT_LT(d.std_error * std::sqrt(double(d.n)), 0.5 * 0.02 * std::sqrt(2.0) * 1.5);
}

TEST(Adaptive, OneAndTwoThreadsAreBitIdentical) {
  auto s = furnace(0.05f, 64);
  FrameOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.tile_size = 7;
  Image a = render_frame(*s, one), b = render_frame(*s, two);
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
}

TEST(Adaptive, ZeroThresholdTakesEverySampleAsBefore) {
  auto fixed = furnace(0, 32);
  auto adaptive = furnace(1e-9f, 32);  // never converged: every pixel takes all samples
  Image a = render_frame(*fixed, {}), b = render_frame(*adaptive, {});
  int n = a.channel_index("samples");
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) EXPECT_EQ(a.pixel(x, y)[n], 32.0f);
  // The sphere's pixels: the same samples summed in the same order, split into passes.
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if (a.pixel(x, y)[3] == 1) {
        ASSERT_EQ(std::memcmp(a.pixel(x, y), b.pixel(x, y), 4 * sizeof(float)), 0);
      }
}

}  // namespace
}  // namespace dermis
