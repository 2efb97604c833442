// The reference estimator's triangle weight (shading/bssrdf/reference.h): positive wherever a
// triangle can carry light (the estimator's unbiasedness needs nothing else), an upper bound
// of the profile beyond the near clamp (what makes it a good density), 0 beyond Rmax.
#include <gtest/gtest.h>

#include <algorithm>

#include "shading/bssrdf/reference.h"
#include "tests/bssrdf/test_profiles.h"

namespace dermis {
namespace {

float shape_sum(const RgbProfile& p, float r) {
  float s = 0;
  for (int c = 0; c < 3; ++c)
    if (p.active(c)) s += p.channels[c].eval(r);
  return s;
}

float largest_clamp(const RgbProfile& p) {
  float e = 0;
  for (int c = 0; c < 3; ++c) {
    float smallest = p.channels[c].rmax();
    for (const WeightedLobe& l : p.channels[c].lobes) smallest = std::min(smallest, l.lobe.rmax());
    e = std::max(e, kReferenceNearClamp * smallest);
  }
  return e;
}

TEST(ReferenceTriangleWeight, PositiveInsideRmaxBoundsTheProfileAndVanishesBeyond) {
  const RgbProfile profiles[] = {make_burley_profile(Rgb(0.8f, 0.6f, 0.4f), Rgb(1, 0.5f, 0.25f), 0.1f),
                                 make_gaussian_profile(Rgb(0.5f, 0.5f, 0.5f), Rgb(0.3f, 0.2f, 0.1f), 1),
                                 make_cubic_profile(Rgb(0.9f, 0.0f, 0.3f), Rgb(1, 1, 0.5f), 2),
                                 test::three_lobe_profile(), make_skin_profile(Rgb(0.8f, 0.5f, 0.4f), 0.1f)};
  for (size_t i = 0; i < std::size(profiles); ++i) {
    const RgbProfile& p = profiles[i];
    ReferenceTriangleWeight g(p);
    float rmax = p.rmax(), e = largest_clamp(p);
    const int n = 400;
    for (int a = 0; a <= n; ++a) {
      float d = rmax * float(a) / n;
      ASSERT_GT(g(d), 0) << "profile " << i << " distance " << d;
      // Every point of a triangle whose nearest point is d away is at r >= d.
      for (int b = a; b <= n; b += 7) {
        float r = std::max(rmax * float(b) / n, e);
        if (r < d) continue;
        EXPECT_GE(g(d) * (1 + 1e-5f), shape_sum(p, r)) << "profile " << i << " distance " << d << " r " << r;
      }
    }
    EXPECT_EQ(g(rmax * 1.01f), 0) << "profile " << i;
    EXPECT_EQ(g(-1), 0) << "profile " << i;
  }
}

}  // namespace
}  // namespace dermis
