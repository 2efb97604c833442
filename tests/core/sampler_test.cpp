#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "src/core/sampler.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

// A (0,2)-sequence in base 2: for N = 2^m points, every elementary interval of area 1/N
// (2^a by 2^(m-a) cells, all a) holds exactly one point.
bool is_02_stratified(const std::vector<Vec2>& pts, int m) {
  size_t n = size_t(1) << m;
  for (int a = 0; a <= m; ++a) {
    int nx = 1 << a, ny = 1 << (m - a);
    std::vector<int> count(n, 0);
    for (const Vec2& p : pts) {
      int cx = std::min(int(p.x * float(nx)), nx - 1), cy = std::min(int(p.y * float(ny)), ny - 1);
      if (++count[size_t(cy) * nx + cx] > 1) return false;
    }
  }
  return true;
}

TEST(Sobol, UnscrambledDimensionsAreZeroTwo) {
  for (int m : {2, 4, 6, 8}) {
    std::vector<Vec2> pts;
    for (uint32_t i = 0; i < (1u << m); ++i)
      pts.push_back({to_unit_float(sobol_dim0(i)), to_unit_float(sobol_dim1(i))});
    EXPECT_TRUE(is_02_stratified(pts, m)) << "m=" << m;
  }
}

TEST(Sampler, EveryPairIsStratifiedPerPixel) {
  // Scrambling and index shuffling must preserve stratification in every dimension pair.
  for (int m : {4, 6, 8}) {
    for (int px : {0, 17}) {
      std::vector<std::vector<Vec2>> dims(6);
      for (uint32_t i = 0; i < (1u << m); ++i) {
        Sampler s(42, px, 3, i);
        for (auto& d : dims) d.push_back(s.next_2d());
      }
      for (size_t d = 0; d < dims.size(); ++d) EXPECT_TRUE(is_02_stratified(dims[d], m)) << "m=" << m << " dim=" << d;
    }
  }
}

TEST(Sampler, ShiftedCopiesStayStratifiedPerPixelAndDiffer) {
  // The k-th shifted copy of a pair (a per-pixel digital shift) is a (0,2)-sequence over the
  // pixel's samples like the pair itself, unlike the hashed extras; k = 0 is the pair.
  for (int m : {4, 6, 8}) {
    for (int px : {0, 17}) {
      for (uint32_t d : {4u, 9u}) {
        std::vector<Vec2> k0, k1, k2, extra;
        for (uint32_t i = 0; i < (1u << m); ++i) {
          Sampler s(42, px, 3, i);
          s.set_dimension(d);
          Vec2 plain = s.next_2d();
          Vec2 c0 = s.shifted_2d(d, 0);
          ASSERT_EQ(c0.x, plain.x);
          ASSERT_EQ(c0.y, plain.y);
          EXPECT_EQ(s.dimension(), d + 1);  // shifted_2d does not move the dimension
          k0.push_back(c0);
          k1.push_back(s.shifted_2d(d, 1));
          k2.push_back(s.shifted_2d(d, 2));
          extra.push_back(s.extra_2d(d, 1));
        }
        EXPECT_TRUE(is_02_stratified(k1, m)) << "m=" << m << " d=" << d;
        EXPECT_TRUE(is_02_stratified(k2, m)) << "m=" << m << " d=" << d;
        if (m == 8) {
          EXPECT_FALSE(is_02_stratified(extra, m)) << "d=" << d;
        }
        int same = 0;
        for (size_t i = 0; i < k0.size(); ++i) same += (k0[i].x == k1[i].x) + (k1[i].x == k2[i].x);
        EXPECT_EQ(same, 0);
      }
    }
  }
}

TEST(Sampler, ShiftedCopiesAreUniform) {
  // Mean and second moment over many pixels at one sample index, within 4 standard errors.
  for (uint32_t k : {1u, 3u}) {
    test::MeanVar mx, my, mxy;
    for (int p = 0; p < 20000; ++p) {
      Sampler s(7, p % 200, p / 200, 5);
      Vec2 v = s.shifted_2d(11, k);
      mx.add(v.x);
      my.add(v.y);
      mxy.add((v.x - 0.5) * (v.y - 0.5));
    }
    EXPECT_NEAR(mx.mean, 0.5, 4 * mx.std_error()) << k;
    EXPECT_NEAR(my.mean, 0.5, 4 * my.std_error()) << k;
    EXPECT_NEAR(mx.variance(), 1.0 / 12, 0.01) << k;
    EXPECT_NEAR(mxy.mean, 0, 4 * mxy.std_error()) << k;
  }
}

TEST(Sampler, PrecomputedPixelKeysGiveTheSameValues) {
  PixelKeys keys(42, 3, 9);
  for (uint32_t i : {0u, 1u, 77u}) {
    Sampler a(42, 3, 9, i), b(keys, i);
    for (uint32_t d = 0; d < PixelKeys::kMaxDims + 5; ++d) {  // past the cache too
      Vec2 va = a.next_2d(), vb = b.next_2d();
      ASSERT_EQ(va.x, vb.x) << d;
      ASSERT_EQ(va.y, vb.y) << d;
    }
  }
}

TEST(Sampler, RandomPointsAreNotStratified) {
  // The check above can fail: independent random points are (almost surely) not (0,2).
  Pcg32 rng(3);
  std::vector<Vec2> pts;
  for (int i = 0; i < 256; ++i) pts.push_back({rng.uniform(), rng.uniform()});
  EXPECT_FALSE(is_02_stratified(pts, 8));
}

TEST(Sampler, DeterministicAndDecorrelated) {
  Sampler a(1, 5, 6, 9), b(1, 5, 6, 9), c(1, 6, 6, 9), d(2, 5, 6, 9);
  Vec2 va = a.next_2d(), vb = b.next_2d(), vc = c.next_2d(), vd = d.next_2d();
  EXPECT_EQ(va.x, vb.x);
  EXPECT_EQ(va.y, vb.y);
  EXPECT_NE(va.x, vc.x);
  EXPECT_NE(va.x, vd.x);
}

TEST(Sampler, UnbiasedMeanOverPixels) {
  // Each coordinate is uniform on [0,1): the mean of x*y over many pixels is 1/4 within
  // the estimator's standard error (pixels decorrelate the scrambles).
  test::MeanVar mv;
  for (int px = 0; px < 4000; ++px) {
    Sampler s(11, px, 0, 3);
    s.set_dimension(5);
    Vec2 u = s.next_2d();
    ASSERT_GE(u.x, 0.0f);
    ASSERT_LT(u.x, 1.0f);
    mv.add(double(u.x) * u.y);
  }
  EXPECT_NEAR(mv.mean, 0.25, 4 * mv.std_error());
}

TEST(Sampler, DimensionsAreIndependent) {
  // Correlation between dimension pairs 0 and 1 across pixels is zero within noise.
  test::MeanVar mv;
  for (int px = 0; px < 4000; ++px) {
    Sampler s(5, px, 1, 0);
    Vec2 a = s.next_2d(), b = s.next_2d();
    mv.add((a.x - 0.5) * (b.x - 0.5));
  }
  EXPECT_NEAR(mv.mean, 0.0, 4 * mv.std_error());
}

}  // namespace
}  // namespace dermis
