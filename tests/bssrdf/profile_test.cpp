// Profiles: closed forms, normalization by quadrature (independent of the sampler),
// the Burley albedo fits, radius sampling by chi-square and the CDF round trip.
#include "shading/bssrdf/profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <cstdio>
#include <numbers>
#include <string>

#include "src/core/sampler.h"
#include "tests/bssrdf/quadrature.h"
#include "tests/bssrdf/test_profiles.h"
#include "tests/support/chi2.h"

namespace dermis {
namespace {

using test::integrate;
using test::kFloatRounding;
constexpr double kPiD = std::numbers::pi;

struct NamedLobe {
  std::string name;
  Lobe lobe;
};
std::vector<NamedLobe> all_lobes() {
  return {{"cubic", Lobe::cubic(0.7f)},
          {"gaussian", Lobe::gaussian(0.04f)},
          {"burley", Lobe::burley(0.05f)},
          {"gaussian_f0.99", Lobe::gaussian(0.3f, 0.99f)},
          {"burley_f0.9999", Lobe::burley(1.5f, 0.9999f)},
          // Cut at a radius inside their Rmax (a probe's sampling profile on an object
          // smaller than the profile, RgbProfile::truncated).
          {"cubic_cut", Lobe::cubic(0.7f).truncated(0.4f)},
          {"gaussian_cut", Lobe::gaussian(0.04f).truncated(0.15f)},
          {"burley_cut", Lobe::burley(0.05f).truncated(0.2f)},
          {"burley_cut_wide", Lobe::burley(0.3f).truncated(0.5f)}};
}

// The paper's formulas, written out again in double (the test's own closed forms).
double closed_form(const Lobe& l, double r) {
  double p = l.parameter();
  switch (l.kind()) {
    case LobeKind::cubic:
      return r < p ? 10 * std::pow(p - r, 3) / (kPiD * std::pow(p, 5)) : 0;
    case LobeKind::gaussian:
      return std::exp(-r * r / (2 * p)) / (2 * kPiD * p);
    case LobeKind::burley:
      return (std::exp(-r / p) + std::exp(-r / (3 * p))) / (8 * kPiD * p * r);
  }
  return 0;
}

TEST(Lobe, EvaluationMatchesClosedForm) {
  for (const NamedLobe& nl : all_lobes()) {
    for (int i = 1; i <= 40; ++i) {
      float r = nl.lobe.rmax() * float(i) / 37.0f;  // why 37: some radii beyond rmax
      double want = closed_form(nl.lobe, r);
      EXPECT_NEAR(nl.lobe.eval_untruncated(r), want, kFloatRounding * want) << nl.name << " r=" << r;
      double want_disk = r < nl.lobe.rmax() ? want / nl.lobe.kept_fraction() : 0;
      EXPECT_NEAR(nl.lobe.pdf_disk(r), want_disk, 2 * kFloatRounding * want_disk) << nl.name;
    }
  }
}

TEST(Lobe, TruncationRadiiAreTheStatedFractions) {
  // Independent expressions of the truncation: a Gaussian keeps 1 - e^(-Rmax^2/2v), so
  // Rmax = sigma sqrt(2 ln(1/(1-f))); Burley's Rmax/d solves e^-x/4 + 3e^(-x/3)/4 = 1 - f.
  Lobe g = Lobe::gaussian(0.25f);
  EXPECT_NEAR(g.rmax(), 0.5 * std::sqrt(2 * std::log(1000.0)), 4 * kFloatRounding * g.rmax());
  Lobe b = Lobe::burley(2.0f);
  double x = b.rmax() / 2.0;
  double tail = 0.25 * std::exp(-x) + 0.75 * std::exp(-x / 3);
  // d(tail)/dx ~ tail/3: a relative float error e of Rmax moves the tail by e x tail / 3.
  EXPECT_NEAR(tail, 1 - double(kBurleyCdfFraction), x * tail * kFloatRounding + 1e-7);
  std::printf("[ truncation ] gaussian Rmax = %.5f sigma, burley Rmax = %.4f d (CDF %.3f)\n", g.rmax() / 0.5, x,
              double(kBurleyCdfFraction));
  EXPECT_EQ(Lobe::cubic(0.3f).kept_fraction(), 1.0f);
}

TEST(Lobe, TruncatedKeepsTheShapeAndCutsItsSupport) {
  for (const NamedLobe& nl : all_lobes()) {
    const Lobe& l = nl.lobe;
    // Not inside its own Rmax, or not a radius: the lobe itself.
    for (float r : {l.rmax(), 2 * l.rmax(), 0.0f, -1.0f, std::numeric_limits<float>::infinity()}) {
      Lobe t = l.truncated(r);
      EXPECT_EQ(t.rmax(), l.rmax()) << nl.name << " r=" << r;
      EXPECT_EQ(t.kept_fraction(), l.kept_fraction()) << nl.name << " r=" << r;
    }
    // Almost none of the lobe inside the cut: kept whole (its density would overflow).
    Lobe tiny = l.truncated(1e-12f * l.rmax());
    EXPECT_EQ(tiny.rmax(), l.rmax()) << nl.name;
    const float r = 0.5f * l.rmax();
    Lobe t = l.truncated(r);
    EXPECT_EQ(t.kind(), l.kind());
    EXPECT_EQ(t.parameter(), l.parameter());
    EXPECT_EQ(t.rmax(), r);
    EXPECT_NEAR(t.kept_fraction(), l.cdf_untruncated(r), kFloatRounding) << nl.name;
    // The same shape inside the cut, renormalized to it; nothing beyond.
    for (float x : {0.01f * r, 0.3f * r, 0.9f * r})
      EXPECT_NEAR(t.pdf_disk(x), l.pdf_disk(x) * l.kept_fraction() / t.kept_fraction(),
                  4 * kFloatRounding * t.pdf_disk(x))
          << nl.name << " x=" << x;
    EXPECT_EQ(t.pdf_disk(1.01f * r), 0.0f) << nl.name;
    EXPECT_LE(t.sample_radius(kOneMinusEpsilon), r) << nl.name;
  }
}

TEST(Lobe, UntruncatedAndDiskProfilesIntegrateToOne) {
  for (const NamedLobe& nl : all_lobes()) {
    const Lobe& l = nl.lobe;
    // Untruncated over the plane: integrate far enough that the tail is below 1e-12.
    double far = l.kind() == LobeKind::cubic
                     ? l.parameter()
                     : (l.kind() == LobeKind::gaussian ? 8 * std::sqrt(l.parameter()) : 90 * l.parameter());
    auto full = integrate([&](double r) { return double(l.eval_untruncated(float(r))) * 2 * kPiD * r; }, {0, far}, 256);
    EXPECT_NEAR(full.value, 1.0, 2 * full.error + kFloatRounding * full.abs_value + 1e-12) << nl.name;
    auto disk = integrate([&](double r) { return double(l.pdf_disk(float(r))) * 2 * kPiD * r; }, {0, l.rmax()}, 256);
    EXPECT_NEAR(disk.value, 1.0, 2 * disk.error + 2 * kFloatRounding * disk.abs_value) << nl.name;
  }
}

TEST(Lobe, CdfIsTheIntegralOfThePdf) {
  for (const NamedLobe& nl : all_lobes()) {
    const Lobe& l = nl.lobe;
    for (double f : {0.001, 0.01, 0.1, 0.3, 0.5, 0.77, 0.95, 1.0}) {
      double r = f * l.rmax();
      auto q = integrate([&](double x) { return double(l.pdf_disk(float(x))) * 2 * kPiD * x; }, {0, r}, 128);
      // Burley's density is held flat below r = 1e-7 d (profile.cpp), which the CDF's closed
      // form is not: they differ by at most the mass below that radius, 1e-7 / 2 of the
      // untruncated lobe's, over the kept fraction (a truncated lobe's can be small).
      double clamp = l.kind() == LobeKind::burley ? 1e-7 / (2 * l.kept_fraction()) : 0.0;
      EXPECT_NEAR(l.cdf(r), q.value, 2 * q.error + 2 * kFloatRounding * q.abs_value + clamp + 1e-12)
          << nl.name << " r=" << r;
    }
  }
}

TEST(Lobe, SampleRadiusInvertsTheCdf) {
  for (const NamedLobe& nl : all_lobes()) {
    const Lobe& l = nl.lobe;
    EXPECT_EQ(l.sample_radius(0.0f), 0.0f) << nl.name;
    EXPECT_LE(l.sample_radius(kOneMinusEpsilon), l.rmax()) << nl.name;
    float prev = 0;
    for (int i = 1; i < 2000; ++i) {
      float r = l.rmax() * float(i) / 2000.0f;
      float u = float(l.cdf(r));
      float back = l.sample_radius(u);
      // why this margin: u is rounded to float (2^-24 relative, u <= 1), which moves the
      // radius by 2^-24 / (dF/dr), dF/dr = 2 pi r pdf(r); the radius is rounded too.
      double slope = 2 * kPiD * r * l.pdf_disk(r);
      double tol = 4 * 0x1p-24 * (r + 1 / slope);
      EXPECT_NEAR(back, r, tol) << nl.name << " u=" << u;
      float s = l.sample_radius(float(i) / 2000.0f);
      EXPECT_GE(s, prev) << nl.name << ": sample_radius must not decrease";
      prev = s;
    }
  }
}

TEST(Mixture, ChannelsIntegrateToOneAndProfilesToTheirAlbedo) {
  for (const auto& [name, p] : test::named_profiles()) {
    for (int c = 0; c < 3; ++c) {
      const ChannelProfile& ch = p.channels[c];
      if (ch.lobes.empty()) continue;
      double wsum = 0;
      std::vector<double> breaks{0};
      for (const WeightedLobe& l : ch.lobes) {
        wsum += l.weight;
        breaks.push_back(l.lobe.rmax());
      }
      EXPECT_NEAR(wsum, 1.0, 4 * 0x1p-24 * ch.lobes.size()) << name;
      // why breaks at every lobe's rmax: the mixture jumps there.
      auto shape = integrate([&](double r) { return double(ch.eval(float(r))) * 2 * kPiD * r; }, breaks, 256);
      EXPECT_NEAR(shape.value, 1.0, 2 * shape.error + 2 * kFloatRounding * shape.abs_value) << name << " c=" << c;
      auto refl = integrate([&](double r) { return double(p.eval(float(r))[c]) * 2 * kPiD * r; }, breaks, 256);
      EXPECT_NEAR(refl.value, p.albedo[c], 2 * refl.error + 3 * kFloatRounding * refl.abs_value) << name << " c=" << c;
    }
  }
}

TEST(Mixture, SkinProfileHasTheSixGaussians) {
  RgbProfile skin = make_skin_profile(Rgb(0.8f, 0.6f, 0.5f), 1.0f);
  EXPECT_EQ(skin.channels[0].lobes.size(), 6u);
  EXPECT_EQ(skin.channels[1].lobes.size(), 5u);  // the 7.41 mm^2 Gaussian has no green
  EXPECT_EQ(skin.channels[2].lobes.size(), 3u);
  EXPECT_NEAR(skin.channels[0].lobes[5].lobe.parameter(), 7.41f, 1e-5f);
  EXPECT_NEAR(skin.rmax(), std::sqrt(-2 * 7.41 * std::log(1 - double(kGaussianCdfFraction))), 1e-4);
}

TEST(BurleyFit, ReflectanceOverThePlaneEqualsTheAlbedo) {
  // The fits choose only the shape d = l / s(A); the profile A s/(8 pi l r)(...) integrates
  // to A for any s. Deviations therefore measure quadrature and float rounding alone,
  // far inside the fits' documented accuracy (3.9-7.7 % mean relative error of the
  // profile's shape against Monte Carlo, which no plane integral can exceed).
  for (BurleyFit fit : {BurleyFit::searchlight_mfp, BurleyFit::diffuse_mfp, BurleyFit::searchlight_dmfp}) {
    double max_dev = 0;
    for (int i = 0; i <= 94; ++i) {
      float a = 0.05f + 0.01f * float(i);
      RgbProfile p = make_burley_profile(Rgb(a), Rgb(0.1f, 0.3f, 1.0f), 2.0f, fit);
      for (int c = 0; c < 3; ++c) {
        const Lobe& l = p.channels[c].lobes[0].lobe;
        double want_d = double(Rgb(0.1f, 0.3f, 1.0f)[c]) * 2.0 / burley_scaling(a, fit);
        EXPECT_NEAR(l.parameter(), want_d, 2 * kFloatRounding * want_d);
        auto q = integrate([&](double r) { return double(p.eval(float(r))[c]) * 2 * kPiD * r; }, {0, l.rmax()}, 256);
        double tol = 2 * q.error + 3 * kFloatRounding * q.abs_value;
        EXPECT_NEAR(q.value, a, tol) << "A=" << a;
        max_dev = std::max(max_dev, std::abs(q.value - a));
        EXPECT_LT(tol, 0.039 * a);  // the margin must stay inside the fit's accuracy
      }
    }
    std::printf("[ burley fit %d ] max |integral R - A| over A in [0.05, 0.99]: %.3g\n", int(fit), max_dev);
  }
  // The fits themselves, at the paper's reference albedo 0.8 and at the ends.
  EXPECT_NEAR(burley_scaling(0.8f, BurleyFit::searchlight_mfp), 1.05f, 1e-6f);
  EXPECT_NEAR(burley_scaling(0.8f, BurleyFit::diffuse_mfp), 1.1f, 1e-6f);
  EXPECT_NEAR(burley_scaling(0.33f, BurleyFit::searchlight_dmfp), 3.5f, 1e-6f);
  EXPECT_NEAR(burley_scaling(0.0f, BurleyFit::searchlight_mfp), 1.85f + 7 * 0.512f, 1e-5f);
  EXPECT_NEAR(burley_scaling(1.0f, BurleyFit::diffuse_mfp), 0.9f + 3.5f * 0.04f, 1e-6f);
}

// ---- chi-square of the radius sampling against pdf_disk ---------------------------------

// Observed and expected counts over `bins` equal radius bins on [0, rmax] (expected from
// quadrature of pdf_disk, never from the lobe's own CDF).
test::Chi2Result radius_chi2(const Lobe& sampled, const Lobe& claimed, int bins, int64_t n, uint64_t seed) {
  std::vector<double> observed(bins, 0.0), expected(bins, 0.0);
  Pcg32 rng(seed);
  float rmax = claimed.rmax();
  for (int64_t i = 0; i < n; ++i) {
    float r = sampled.sample_radius(rng.uniform());
    int b = std::min(int(r / rmax * bins), bins - 1);
    observed[b] += 1;
  }
  for (int b = 0; b < bins; ++b) {
    double r0 = rmax * double(b) / bins, r1 = rmax * double(b + 1) / bins;
    expected[b] =
        double(n) *
        integrate([&](double r) { return double(claimed.pdf_disk(float(r))) * 2 * kPiD * r; }, {r0, r1}, 8).value;
  }
  return test::chi2_test_frequencies(observed, expected, test::sidak_significance(0.01, test::kChi2TestCount));
}

TEST(RadiusSampling, ChiSquareAgainstDiskPdf) {
  uint64_t seed = 11;
  for (const NamedLobe& nl : all_lobes()) {
    test::Chi2Result r = radius_chi2(nl.lobe, nl.lobe, 51, 1000000, seed++);
    EXPECT_FALSE(r.reject) << nl.name << ": " << r.message << " p=" << r.p_value;
  }
}

TEST(RadiusSampling, ChiSquareRejectsAWrongPdf) {
  // Deliberately wrong claims: a Gaussian 4 % wider, a Burley lobe whose d came from the
  // other fit, a cubic claimed with the Gaussian's shape. Each must be rejected.
  struct Case {
    Lobe sampled, claimed;
  };
  float a = 0.6f;
  for (const Case& c : {Case{Lobe::gaussian(0.04f), Lobe::gaussian(0.04f * 1.04f)},
                        Case{Lobe::burley(0.1f / burley_scaling(a, BurleyFit::searchlight_mfp)),
                             Lobe::burley(0.1f / burley_scaling(a, BurleyFit::diffuse_mfp))},
                        Case{Lobe::cubic(0.5f), Lobe::gaussian(sqr(0.5f / 3.7169f))}}) {
    test::Chi2Result r = radius_chi2(c.sampled, c.claimed, 51, 1000000, 5);
    EXPECT_TRUE(r.reject) << "a wrong pdf passed: p=" << r.p_value;
  }
}

}  // namespace
}  // namespace dermis
