#pragma once
/// Shared by the shading tests. The suite's chi-square tests share one family-wise
/// significance (0.01), Šidák-corrected over all of them: each file's case list is
/// static_assert-ed against its count here.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "shading/bsdf/bsdf.h"
#include "src/core/sampling.h"
#include "tests/support/chi2.h"

namespace dermis::test {

inline constexpr int kVndfChi2Cases = 10;    // microfacet_test.cpp
inline constexpr int kDiffuseChi2Cases = 1;  // bsdf_test.cpp
inline constexpr int kCoatedChi2Cases = 9;   // coated_diffuse_test.cpp
inline constexpr int kShadingChi2Tests = kVndfChi2Cases + kDiffuseChi2Cases + kCoatedChi2Cases;

/// Options used by every acceptance test of the suite (and by the negative tests, so that
/// they prove rejection at the very threshold the suite uses).
inline Chi2Options shading_chi2_options(uint64_t seed) {
  Chi2Options o;
  o.x_bins = 21;
  o.y_bins = 41;
  o.sample_count = 1000000;
  o.seed = seed;
  o.significance = 0.01;
  o.test_count = kShadingChi2Tests;
  return o;
}

/// Direction from the local frame's polar angle in degrees (azimuth 0).
inline Vec3 direction_at_degrees(float theta_deg) {
  float t = theta_deg * kPi / 180;
  return {std::sin(t), 0, std::cos(t)};
}

/// sample() of a BSDF as a chi-square sampler (its 2D sample from rng).
inline DirectionSampler bsdf_sampler(const Bsdf& bsdf, Vec3 wo) {
  return [&bsdf, wo](Pcg32& rng) -> std::optional<Vec3> {
    Vec2 u(rng.uniform(), rng.uniform());
    auto s = bsdf.sample(wo, u);
    if (!s) return std::nullopt;
    return s->wi;
  };
}

inline constexpr double kPiD = std::numbers::pi;
/// A coloured albedo, so that per-channel mistakes show.
inline const Rgb kAlbedo(0.8f, 0.5f, 0.2f);

/// Uniform direction on the upper hemisphere.
inline Vec3 random_upper(Pcg32& rng) { return square_to_uniform_cone(Vec2(rng.uniform(), rng.uniform()), 0.0f); }

inline void expect_rgb_near(Rgb a, Rgb b, float rel, const char* what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(a[c], b[c], rel * std::max(std::abs(b[c]), 1e-6f)) << what << " channel " << c;
}

}  // namespace dermis::test
