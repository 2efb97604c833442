#include "shading/bsdf/bsdf.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/shading/shading_test_util.h"

namespace dermis::test {
namespace {

TEST(Diffuse, EvalIsAlbedoOverPi) {
  Bsdf b = Bsdf::diffuse(kAlbedo);
  Pcg32 rng(1);
  for (int i = 0; i < 100; ++i) {
    Vec3 wo = random_upper(rng), wi = random_upper(rng);
    expect_rgb_near(b.eval(wo, wi), kAlbedo * kInvPi, 1e-6f, "eval");
    EXPECT_NEAR(b.pdf(wo, wi), wi.z * kInvPi, 1e-7f);
    EXPECT_TRUE(b.eval(wo, Vec3(wi.x, wi.y, -wi.z)).is_black());
    EXPECT_TRUE(b.eval(Vec3(wo.x, wo.y, -wo.z), wi).is_black());
    EXPECT_EQ(b.pdf(wo, Vec3(wi.x, wi.y, -wi.z)), 0.0f);
  }
  EXPECT_EQ(b.albedo(), kAlbedo);
  // Albedos outside [0, 1] would create or destroy energy unphysically: clamped.
  EXPECT_EQ(Bsdf::diffuse(Rgb(1.5f, -0.2f, std::nanf(""))).albedo(), Rgb(1, 0, 0));
}

TEST(Diffuse, SampleWeightIsTheAlbedo) {
  Bsdf b = Bsdf::diffuse(kAlbedo);
  Pcg32 rng(2);
  for (int i = 0; i < 1000; ++i) {
    Vec3 wo = random_upper(rng);
    auto s = b.sample(wo, Vec2(rng.uniform(), rng.uniform()));
    ASSERT_TRUE(s);
    EXPECT_GT(s->wi.z, 0);
    EXPECT_NEAR(s->pdf, b.pdf(wo, s->wi), 1e-6f * s->pdf);
    expect_rgb_near(s->weight, b.eval(wo, s->wi) * (s->wi.z / s->pdf), 1e-5f, "weight");
  }
  EXPECT_FALSE(b.sample(Vec3(0, 0.6f, -0.8f), Vec2(0.3f, 0.3f)));
}

TEST(Diffuse, PdfIntegratesToOne) {
  Bsdf b = Bsdf::diffuse(kAlbedo);
  Vec3 wo = direction_at_degrees(30);
  EXPECT_NEAR(integrate_sphere([&](Vec3 wi) { return double(b.pdf(wo, wi)); }), 1.0, 1e-6);
}

static_assert(kDiffuseChi2Cases == 1);

TEST(DiffuseChi2, SamplesFollowThePdf) {
  Bsdf b = Bsdf::diffuse(kAlbedo);
  Vec3 wo = direction_at_degrees(30);
  auto r = chi2_test_directions(
      bsdf_sampler(b, wo), [&](Vec3 wi) { return double(b.pdf(wo, wi)); }, shading_chi2_options(41));
  EXPECT_FALSE(r.reject) << r.message;
}

}  // namespace
}  // namespace dermis::test
