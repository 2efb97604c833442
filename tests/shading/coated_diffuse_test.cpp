#include "shading/bsdf/coated_diffuse.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "shading/bsdf/bsdf.h"
#include "shading/bsdf/fresnel.h"
#include "src/core/sampling.h"
#include "tests/shading/shading_test_util.h"
#include "tests/support/stats.h"

namespace dermis::test {
namespace {

// Independent double-precision coat term: Walter et al. 2007 eq. 20 with the trigonometric
// D (eq. 33) and Heitz 2014's Lambda (eq. 72), height-correlated G2.
double coat_term_reference(Vec3 wo, Vec3 wi, double alpha, double eta) {
  auto lambda = [&](double c) { return (-1 + std::sqrt(1 + alpha * alpha * (1 - c * c) / (c * c))) / 2; };
  Vec3 h = normalize(wo + wi);
  double c = h.z, c2 = c * c, tan2 = (1 - c2) / c2, a2 = alpha * alpha;
  double D = a2 / (kPiD * c2 * c2 * (a2 + tan2) * (a2 + tan2));
  double G2 = 1 / (1 + lambda(wo.z) + lambda(wi.z));
  return fresnel_dielectric(dot(wo, h), float(eta)) * D * G2 / (4 * wo.z * wi.z);
}

TEST(CoatedDiffuse, CoatTermMatchesTheMicrofacetFormula) {
  Pcg32 rng(3);
  for (float rough : {0.1f, 0.3f, 0.7f, 1.0f}) {
    CoatedDiffuse c(kAlbedo, rough, 1.5f);
    for (int i = 0; i < 300; ++i) {
      Vec3 wo = random_upper(rng), wi = random_upper(rng);
      if (wo.z < 0.01f || wi.z < 0.01f) continue;
      double ref = coat_term_reference(wo, wi, rough * rough, 1.5);
      EXPECT_NEAR(c.eval_coat(wo, wi), ref, 1e-4 * ref + 1e-9) << rough;
    }
  }
}

TEST(CoatedDiffuse, SmoothCoatBaseMatchesTheLayeredClosedForm) {
  // For a smooth coat the base is the classical smooth-layer term
  // a (1 - F(mu_o)) (1 - F(mu_i)) / (pi (eta^2 (1 - a) + a (1 - Fdr))), up to the table's
  // bias (1e-3 in Fbar).
  Pcg32 rng(4);
  for (float eta : {1.33f, 1.5f, 2.0f}) {
    CoatedDiffuse c(kAlbedo, 0.0f, eta);
    double K = 1 - fresnel_dielectric_hemispherical(eta);
    for (int i = 0; i < 200; ++i) {
      Vec3 wo = random_upper(rng), wi = random_upper(rng);
      if (wo.z < 0.2f || wi.z < 0.2f) continue;
      Rgb base = c.eval_base(wo, wi);
      double t = (1 - fresnel_dielectric(wo.z, eta)) * (1 - fresnel_dielectric(wi.z, eta));
      for (int ch = 0; ch < 3; ++ch) {
        double a = kAlbedo[ch];
        double ref = a * t / (kPiD * (eta * eta * (1 - a) + a * K));
        EXPECT_NEAR(base[ch], ref, 4e-3 * ref) << eta;
      }
    }
  }
}

TEST(CoatedDiffuse, IndexMatchedCoatIsPlainDiffuse) {
  Bsdf b = Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.0f);
  EXPECT_FALSE(b.is_coated());
  Vec3 wo = direction_at_degrees(20), wi = direction_at_degrees(50);
  expect_rgb_near(b.eval(wo, wi), kAlbedo * kInvPi, 1e-6f, "eval");
  EXPECT_TRUE(Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.5f).is_coated());
}

TEST(CoatedDiffuse, NearlyIndexMatchedCoatFadesIntoTheBase) {
  // Between ior 1 and 1.05 the BSDF is the convex blend of the bare base and the 1.05 coat.
  CoatedDiffuse half(kAlbedo, 0.3f, 1.025f), full(kAlbedo, 0.3f, 1.05f);
  EXPECT_FLOAT_EQ(half.coat_weight(), 0.5f);
  EXPECT_FLOAT_EQ(full.coat_weight(), 1.0f);
  Pcg32 rng(8);
  for (int i = 0; i < 100; ++i) {
    Vec3 wo = random_upper(rng), wi = random_upper(rng);
    Rgb expected = full.eval(wo, wi) * 0.5f + kAlbedo * (0.5f * kInvPi);
    expect_rgb_near(half.eval(wo, wi), expected, 1e-5f, "blend");
    float pdf = 0.5f * full.pdf(wo, wi) + 0.5f * wi.z * kInvPi;
    EXPECT_NEAR(half.pdf(wo, wi), pdf, 1e-5f * pdf);
  }
  // Continuous with plain diffuse at ior 1.
  Vec3 wo = direction_at_degrees(20), wi = direction_at_degrees(50);
  Rgb just_above = Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.0002f).eval(wo, wi);
  expect_rgb_near(just_above, Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.0f).eval(wo, wi), 1e-2f, "continuity");
}

TEST(CoatedDiffuse, BlackBaseLeavesOnlyTheCoat) {
  CoatedDiffuse c(Rgb(0), 0.4f, 1.5f);
  Vec3 wo = direction_at_degrees(35), wi = Vec3(-0.5f, 0.1f, 0.86f);
  wi = normalize(wi);
  EXPECT_TRUE(c.eval_base(wo, wi).is_black());
  EXPECT_FLOAT_EQ(c.eval(wo, wi).g, c.eval_coat(wo, wi));
  EXPECT_FLOAT_EQ(c.coat_probability(wo.z), 1.0f);
}

TEST(CoatedDiffuse, BelowTheHorizonIsZero) {
  Bsdf b = Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.5f);
  Vec3 up = direction_at_degrees(30), down(up.x, up.y, -up.z);
  EXPECT_TRUE(b.eval(up, down).is_black());
  EXPECT_TRUE(b.eval(down, up).is_black());
  EXPECT_EQ(b.pdf(up, down), 0.0f);
  EXPECT_EQ(b.pdf(down, up), 0.0f);
  EXPECT_FALSE(b.sample(down, Vec2(0.5f, 0.5f)));
  EXPECT_EQ(b.albedo(), kAlbedo);
}

struct Params {
  float roughness, ior;
};
constexpr std::array<Params, 6> kParams{
    {{0.0f, 1.5f}, {0.1f, 1.5f}, {0.3f, 1.5f}, {0.7f, 1.5f}, {1.0f, 1.33f}, {0.3f, 2.5f}}};

TEST(CoatedDiffuse, Reciprocity) {
  Pcg32 rng(5);
  for (Params p : kParams) {
    Bsdf b = Bsdf::coated_diffuse(kAlbedo, p.roughness, p.ior);
    for (int i = 0; i < 2000; ++i) {
      Vec3 wo = random_upper(rng), wi = random_upper(rng);
      Rgb f = b.eval(wo, wi), g = b.eval(wi, wo);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(f[c], g[c], 2e-4f * f[c] + 1e-7f) << p.roughness;
    }
  }
}

TEST(CoatedDiffuse, SampleWeightIsEvalCosOverPdf) {
  Pcg32 rng(6);
  for (Params p : kParams) {
    Bsdf b = Bsdf::coated_diffuse(kAlbedo, p.roughness, p.ior);
    int valid = 0;
    for (int i = 0; i < 5000; ++i) {
      Vec3 wo = random_upper(rng);
      auto s = b.sample(wo, Vec2(rng.uniform(), rng.uniform()));
      if (!s) continue;
      ++valid;
      ASSERT_GT(s->wi.z, 0);
      ASSERT_NEAR(length(s->wi), 1.0f, 1e-5f);
      float pdf = b.pdf(wo, s->wi);
      ASSERT_NEAR(s->pdf, pdf, 2e-4f * pdf);
      Rgb expected = b.eval(wo, s->wi) * (s->wi.z / pdf);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(s->weight[c], expected[c], 2e-4f * expected[c] + 1e-7f);
    }
    EXPECT_GT(valid, 4500) << p.roughness;
  }
}

struct CoatCase {
  float roughness, theta_deg;
};
constexpr std::array<CoatCase, 9> kCoatCases{{
    {0.1f, 10},
    {0.1f, 55},
    {0.1f, 85},
    {0.3f, 10},
    {0.3f, 55},
    {0.3f, 85},
    {0.7f, 10},
    {0.7f, 55},
    {0.7f, 85},
}};
static_assert(kCoatCases.size() == kCoatedChi2Cases);

class CoatedChi2 : public ::testing::TestWithParam<CoatCase> {};

TEST_P(CoatedChi2, SamplesFollowThePdf) {
  CoatCase c = GetParam();
  Bsdf b = Bsdf::coated_diffuse(kAlbedo, c.roughness, 1.5f);
  Vec3 wo = direction_at_degrees(c.theta_deg);
  auto r = chi2_test_directions(
      bsdf_sampler(b, wo), [&](Vec3 wi) { return double(b.pdf(wo, wi)); },
      shading_chi2_options(uint64_t(c.roughness * 10) * 97 + uint64_t(c.theta_deg)));
  EXPECT_FALSE(r.reject) << r.message;
}

TEST_P(CoatedChi2, PdfIntegratesToOneLessTheRejectedSamples) {
  // sample() returns nullopt when the coat mirrors wo below the horizon, and pdf() omits the
  // same mass: the integral must equal the share of valid samples (and be 1 at most).
  CoatCase c = GetParam();
  Bsdf b = Bsdf::coated_diffuse(kAlbedo, c.roughness, 1.5f);
  Vec3 wo = direction_at_degrees(c.theta_deg);
  double integral = integrate_sphere([&](Vec3 wi) { return double(b.pdf(wo, wi)); });
  MeanVar valid;
  Pcg32 rng(31);
  for (int i = 0; i < 200000; ++i) valid.add(b.sample(wo, Vec2(rng.uniform(), rng.uniform())) ? 1.0 : 0.0);
  EXPECT_LE(integral, 1.0 + 1e-4);
  EXPECT_NEAR(integral, valid.mean, 4 * valid.std_error() + 1e-4);
  if (c.roughness <= 0.3f && c.theta_deg < 60) {
    EXPECT_GT(integral, 0.995);  // little is lost on smooth coats away from grazing
  }
}

INSTANTIATE_TEST_SUITE_P(Coated, CoatedChi2, ::testing::ValuesIn(kCoatCases),
                         [](const ::testing::TestParamInfo<CoatCase>& info) {
                           return "roughness" + std::to_string(int(info.param.roughness * 10 + 0.5f)) + "_theta" +
                                  std::to_string(int(info.param.theta_deg));
                         });

TEST(CoatedNegative, ChiSquareRejectsAMixtureWithTheWrongLobeWeights) {
  // A classic mixture bug: pdf() weighting the lobes differently from sample() (here an
  // even split instead of the Fresnel-based choice). Each lobe is right; the sum is not.
  CoatedDiffuse coat(kAlbedo, 0.3f, 1.5f);
  Bsdf b = Bsdf::coated_diffuse(kAlbedo, 0.3f, 1.5f);
  Vec3 wo = direction_at_degrees(40);
  ASSERT_LT(coat.coat_probability(wo.z), 0.2f);
  auto wrong_pdf = [&](Vec3 wi) {
    if (!(wi.z > 0)) return 0.0;
    return 0.5 * coat.distribution().reflection_pdf(wo, wi) + 0.5 * wi.z / kPiD;
  };
  auto r = chi2_test_directions(bsdf_sampler(b, wo), wrong_pdf, shading_chi2_options(43));
  EXPECT_TRUE(r.reject) << r.message;
}

// ---------------------------------------------------------------- energy

TEST(CoatedDiffuse, TheLobeChoiceIsNestedInTheFirstNumber) {
  // u.x below coat_probability takes the coat (a near-mirror lobe here: the direction is
  // close to the reflection), above it the diffuse lobe with u.x rescaled and mirrored: the
  // cosine sample of (1 - (x - p) / (1 - p), u.y), bit for bit. So the choice is stratified
  // with the direction by the same pair; with a number of its own it was not.
  CoatedDiffuse c(kAlbedo, 0.05f, 1.5f);
  const Vec3 wo = direction_at_degrees(40), mirror(-wo.x, -wo.y, wo.z);
  const float p = c.coat_probability(wo.z);
  ASSERT_GT(p, 0.01f);
  ASSERT_LT(p, 0.99f);
  const int n = 4000;
  int coat = 0;
  for (int i = 0; i < n; ++i) {
    const float x = (float(i) + 0.5f) / n, y = 0.37f;
    auto s = c.sample(wo, Vec2(x, y));
    if (x < p) {
      if (s) {
        ++coat;
        EXPECT_GT(dot(s->wi, mirror), 0.9f) << "x " << x;
      }
    } else {
      ASSERT_TRUE(s) << "x " << x;
      const float r = std::min((x - p) / (1 - p), kOneMinusEpsilon);
      const Vec3 want = square_to_cosine_hemisphere(Vec2(std::min(1 - r, kOneMinusEpsilon), y));
      EXPECT_EQ(s->wi.x, want.x) << "x " << x;
      EXPECT_EQ(s->wi.y, want.y) << "x " << x;
      EXPECT_EQ(s->wi.z, want.z) << "x " << x;
    }
  }
  EXPECT_GT(coat, 0);
}

// Directional albedo for albedo 1 by Monte Carlo through sample(): never above 1 (within
// its standard error), at every angle, roughness and index.
TEST(CoatedDiffuse, WhiteAlbedoNeverCreatesEnergy) {
  Pcg32 rng(51);
  for (float rough : {0.0f, 0.1f, 0.3f, 0.5f, 0.7f, 1.0f})
    for (float ior : {1.02f, 1.05f, 1.1f, 1.33f, 1.5f, 2.0f, 3.0f}) {
      Bsdf b = Bsdf::coated_diffuse(Rgb(1), rough, ior);
      for (float deg : {0.0f, 30.0f, 60.0f, 75.0f, 85.0f, 89.0f}) {
        Vec3 wo = direction_at_degrees(deg);
        MeanVar albedo;
        for (int i = 0; i < 40000; ++i) {
          auto s = b.sample(wo, Vec2(rng.uniform(), rng.uniform()));
          albedo.add(s ? double(s->weight.average()) : 0.0);
        }
        EXPECT_LE(albedo.mean, 1 + 4 * albedo.std_error())
            << "roughness " << rough << " ior " << ior << " theta " << deg << " +- " << albedo.std_error();
        // ... and a smooth coat loses almost nothing away from grazing.
        if (rough <= 0.1f && deg <= 60) {
          EXPECT_GT(albedo.mean, 0.99 - 4 * albedo.std_error());
        }
        // Single-scattering GGX loses what masking removes: up to ~20 % for roughness 1.
        EXPECT_GT(albedo.mean, 0.75);
      }
    }
}

// The same bound by deterministic quadrature of eval cos over the hemisphere, which does not
// rely on sample(): it also checks the Monte Carlo estimate above is unbiased.
TEST(CoatedDiffuse, WhiteAlbedoByQuadratureAgreesAndIsBounded) {
  for (float rough : {0.1f, 0.3f, 0.7f})
    for (float ior : {1.33f, 2.0f})
      for (float deg : {0.0f, 45.0f, 80.0f}) {
        Bsdf b = Bsdf::coated_diffuse(Rgb(1), rough, ior);
        Vec3 wo = direction_at_degrees(deg);
        double quad = integrate_sphere([&](Vec3 wi) { return double(b.eval(wo, wi).g) * std::max(0.0f, wi.z); });
        EXPECT_LE(quad, 1.0 + 1e-5) << rough << " " << ior << " " << deg;
        MeanVar mc;
        Pcg32 rng(61);
        for (int i = 0; i < 100000; ++i) {
          auto s = b.sample(wo, Vec2(rng.uniform(), rng.uniform()));
          mc.add(s ? double(s->weight.g) : 0.0);
        }
        EXPECT_NEAR(mc.mean, quad, 4 * mc.std_error() + 1e-4) << rough << " " << ior << " " << deg;
      }
}

}  // namespace
}  // namespace dermis::test
