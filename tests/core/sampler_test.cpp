#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>
#include <vector>

#include "src/core/sampler.h"
#include "src/render/sampler_dims.h"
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

// A (t,m,s)-net in base 2: for N = 2^m points in [0,1)^s, every elementary box of volume
// 2^(t-m) (2^a_1 by ... by 2^a_s cells with a_1 + ... + a_s = m - t) holds exactly 2^t points.
bool is_net(const std::vector<std::vector<float>>& pts, int m, int t) {
  const int s = int(pts.front().size());
  std::vector<int> a(size_t(s), 0);
  // every composition of m - t into s parts
  std::function<bool(int, int)> rec = [&](int j, int left) -> bool {
    if (j == s - 1) {
      a[size_t(j)] = left;
      std::map<std::vector<int>, int> count;
      for (const auto& p : pts) {
        std::vector<int> cell(static_cast<size_t>(s));
        for (int q = 0; q < s; ++q) cell[size_t(q)] = std::min(int(p[size_t(q)] * float(1 << a[size_t(q)])), (1 << a[size_t(q)]) - 1);
        ++count[cell];
      }
      for (const auto& [cell, c] : count)
        if (c != (1 << t)) return false;
      return int(count.size()) == (1 << (m - t));
    }
    for (int v = 0; v <= left; ++v) {
      a[size_t(j)] = v;
      if (!rec(j + 1, left - v)) return false;
    }
    return true;
  };
  return rec(0, m - t);
}

TEST(Sobol, FirstEightDimensionsAreNetsWithinSobolsBound) {
  // Sobol's bound: the first s dimensions (or any set of them) form a (t,s)-sequence with t
  // the sum of the degrees of their primitive polynomials less one each (x for van der
  // Corput, x + 1, x^2 + x + 1, x^3 + x + 1, x^3 + x^2 + 1, x^4 + x + 1, x^4 + x^3 + 1,
  // x^5 + x^2 + 1): 0, 0, 1, 2, 2, 3, 3, 4. Wrong direction numbers (an even m_i, a
  // polynomial that is not primitive) break it.
  // Dimension 1 against its direction numbers computed here: the rows of Pascal's triangle
  // mod 2 (x + 1), v_0 = 1/2, v_k = v_{k-1} xor v_{k-1} / 2, xor-ed over the index's bits.
  uint32_t pascal[32];
  pascal[0] = 1u << 31;
  for (int k = 1; k < 32; ++k) pascal[k] = pascal[k - 1] ^ (pascal[k - 1] >> 1);
  for (uint32_t i = 0; i < 300; ++i) {
    uint32_t expect = 0;
    for (int k = 0; k < 32; ++k)
      if (i & (1u << k)) expect ^= pascal[k];
    ASSERT_EQ(sobol_dim(1, i), expect) << i;
    ASSERT_EQ(sobol_dim1(i), expect) << i;
  }
  for (uint32_t i = 0; i < 300; ++i) ASSERT_EQ(sobol_dim(0, i), sobol_dim0(i)) << i;
  const int t_of[8] = {0, 0, 1, 2, 2, 3, 3, 4};
  // The first 2^m points of the dimensions `dims`, and their bound t.
  auto points = [](const std::vector<int>& dims, int m) {
    std::vector<std::vector<float>> pts;
    for (uint32_t i = 0; i < (1u << m); ++i) {
      std::vector<float> p;
      for (int d : dims) p.push_back(to_unit_float(sobol_dim(uint32_t(d), i)));
      pts.push_back(p);
    }
    return pts;
  };
  auto bound = [&](const std::vector<int>& dims) {
    int t = 0;
    for (int d : dims) t += t_of[d];
    return t;
  };
  for (int m : {4, 6, 8, 10}) {
    for (int d = 0; d < 8; ++d)  // each dimension alone: one point per 1/2^m
      EXPECT_TRUE(is_net(points({d}, m), m, 0)) << "m=" << m << " d=" << d;
    // The first s dimensions; dimensions 6 and 7 with the first two, and with each other
    // (their t: 3, 4 and 7).
    for (const std::vector<int>& dims : std::vector<std::vector<int>>{
             {0, 1}, {0, 1, 2, 3}, {0, 1, 2, 3, 4, 5}, {0, 1, 6}, {0, 1, 7}, {6, 7}}) {
      const int t = bound(dims);
      if (t >= m) continue;  // t = m says nothing
      EXPECT_TRUE(is_net(points(dims, m), m, t))
          << "m=" << m << " dims " << dims.front() << ".." << dims.back() << " (" << dims.size() << ") t=" << t;
    }
  }
  // The two new dimensions against each earlier one over 2^12 and 2^14 points, where the
  // pairs' bounds are strict enough to reject a reducible polynomial (an even m_i breaks
  // the earlier checks already).
  for (int m : {12, 14})
    for (int d : {6, 7})
      for (int a = 1; a < d; ++a)
        EXPECT_TRUE(is_net(points({a, d}, m), m, bound({a, d}))) << "m=" << m << " dims " << a << " and " << d;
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

TEST(Sampler, JointPairsAreOneNetWithTheirFirstPair) {
  // Pairs 0 and 1 of joint_2d are Sobol' dimensions 0-3 of one shuffled index, each
  // dimension Owen-scrambled: over a pixel's first 2^m samples a (3,m,4)-net (scrambling and
  // the index shuffle keep the net), with or without the pixel's digital shift (k). Two
  // independently padded pairs are not.
  for (int m : {6, 8, 10}) {
    for (int px : {0, 17}) {
      for (uint32_t k : {0u, 5u}) {
        std::vector<std::vector<float>> joint, padded, third, fourth;
        std::vector<Vec2> second;
        for (uint32_t i = 0; i < (1u << m); ++i) {
          Sampler s(42, px, 3, i);
          Vec2 a = s.joint_2d(7, 0, k), b = s.joint_2d(7, 1, k), c = s.joint_2d(7, 2, k), e = s.joint_2d(7, 3, k);
          Vec2 sk = s.shifted_2d(7, k);
          ASSERT_EQ(a.x, sk.x);  // pair 0 is the shifted pair itself
          ASSERT_EQ(a.y, sk.y);
          joint.push_back({a.x, a.y, b.x, b.y});
          third.push_back({a.x, a.y, b.x, b.y, c.x, c.y});
          fourth.push_back({a.x, a.y, e.x, e.y});
          second.push_back(b);
          s.set_dimension(8);
          Vec2 p = s.next_2d();
          padded.push_back({a.x, a.y, p.x, p.y});
        }
        EXPECT_TRUE(is_net(joint, m, 3)) << "m=" << m << " px=" << px << " k=" << k;
        EXPECT_FALSE(is_net(padded, m, 3)) << "m=" << m << " px=" << px << " k=" << k;
        if (m == 10) {  // Sobol's bound for six
          EXPECT_TRUE(is_net(third, m, 8)) << "px=" << px << " k=" << k;
        }
        // The fourth pair with the first (the shutter time's net): dimensions 0, 1, 6, 7.
        if (m >= 8) {
          EXPECT_TRUE(is_net(fourth, m, 7)) << "m=" << m << " px=" << px << " k=" << k;
        }
        // The second pair alone: Sobol' dimensions 2-3 are a (3,m,2)-net (degrees 2 and 3).
        std::vector<std::vector<float>> sec;
        for (const Vec2& v : second) sec.push_back({v.x, v.y});
        EXPECT_TRUE(is_net(sec, m, 3)) << "m=" << m;
      }
    }
  }
}

TEST(Sampler, ShutterTimeIsOneNetWithTheFirstVertex) {
  // The shutter time (shutter_time_sample) and bounce 0's probe pair are Sobol' dimensions
  // 0, 1 and 6 of one point: a (3,m,3)-net over a pixel's samples. With bounce 1's probe pair
  // (padded independently) they are not one.
  for (int m : {6, 8, 10}) {
    for (int px : {0, 9}) {
      std::vector<std::vector<float>> first, second;
      for (uint32_t i = 0; i < (1u << m); ++i) {
        Sampler s(3, px, 4, i);
        const float t = shutter_time_sample(s);
        BounceSampler b0(s, 0), b1(s, 1);
        const Vec2 p0 = b0.get(BounceDim::probe), p1 = b1.get(BounceDim::probe);
        first.push_back({p0.x, p0.y, t});
        second.push_back({p1.x, p1.y, t});
      }
      EXPECT_TRUE(is_net(first, m, 3)) << "m=" << m << " px=" << px;
      EXPECT_FALSE(is_net(second, m, 3)) << "m=" << m << " px=" << px;
    }
  }
}

TEST(Sampler, ExitLightPickIsOneNetWithTheProbe) {
  // The light's choice at a subsurface exit (exit_light_pick) and the probe pair are Sobol'
  // dimensions 0, 1 and 7 of one point: a (4,m,3)-net over a pixel's samples, for the first hit
  // (k = 0) and a later one's copy (k = 2, with the probe's shifted copy 2). The padded pick
  // number it replaced (BounceDim::pick) is not one with the probe.
  for (int m : {6, 8, 10}) {
    for (int px : {0, 9}) {
      for (uint32_t k : {0u, 2u}) {
        std::vector<std::vector<float>> joint, padded;
        for (uint32_t i = 0; i < (1u << m); ++i) {
          Sampler s(3, px, 4, i);
          BounceSampler b(s, 1);
          const float pick = exit_light_pick(b, k);
          const Vec2 p = k == 0 ? b.get(BounceDim::probe) : b.shifted(BounceDim::probe, k);
          const float old_pick = b.get(BounceDim::pick).x;
          joint.push_back({p.x, p.y, pick});
          padded.push_back({p.x, p.y, old_pick});
        }
        // t = 4: Sobol's bound for dimensions 0, 1 and 7 (polynomials of degree 1, 1, 5)
        EXPECT_TRUE(is_net(joint, m, 4)) << "m=" << m << " px=" << px << " k=" << k;
        EXPECT_FALSE(is_net(padded, m, 4)) << "m=" << m << " px=" << px << " k=" << k;
      }
    }
  }
}

TEST(Sampler, JointPairsAreUniform) {
  // Mean, variance and correlation of the second and third pairs over many pixels at one
  // sample index, within 4 standard errors.
  for (uint32_t j : {1u, 2u, 3u}) {
    for (uint32_t k : {0u, 3u}) {
      test::MeanVar mx, my, mxy, mx0;
      for (int p = 0; p < 20000; ++p) {
        Sampler s(7, p % 200, p / 200, 5);
        Vec2 v = s.joint_2d(11, j, k), v0 = s.joint_2d(11, 0, k);
        mx.add(v.x);
        my.add(v.y);
        mxy.add((v.x - 0.5) * (v.y - 0.5));
        mx0.add((v.x - 0.5) * (v0.x - 0.5));
      }
      EXPECT_NEAR(mx.mean, 0.5, 4 * mx.std_error()) << j << " " << k;
      EXPECT_NEAR(my.mean, 0.5, 4 * my.std_error()) << j << " " << k;
      EXPECT_NEAR(mx.variance(), 1.0 / 12, 0.01) << j << " " << k;
      EXPECT_NEAR(mxy.mean, 0, 4 * mxy.std_error()) << j << " " << k;
      EXPECT_NEAR(mx0.mean, 0, 4 * mx0.std_error()) << j << " " << k;
    }
  }
}

TEST(Sampler, JointPairsStratifyAProductThatPaddedPairsDoNot) {
  // The reason for joint pairs: a product of a step in one pair (a probe's channel weight)
  // and a disk indicator in the other (a light sample's visibility). Padded pairs leave the
  // product's interaction at the Monte Carlo rate; as one net it is stratified too. Squared
  // errors of the 256-sample mean over 600 pixels, compared with their standard errors.
  auto f = [](Vec2 a, Vec2 b) {
    double w = (a.x < 1.0 / 3 ? 2.6 : 0.2) * (0.8 + 0.4 * a.y);
    double d = ((b.x - 0.3) * (b.x - 0.3) + (b.y - 0.6) * (b.y - 0.6) < 0.2 ? 1.0 : 0.3) * (1 + 0.3 * b.x);
    return w * d;
  };
  // The exact mean: E[w] E[d] (the pairs are independent uniform in either case).
  const double ew = (2.6 / 3 + 0.2 * 2 / 3) * 1.0;
  // E[d] by a fine grid (the disk of radius sqrt(0.2) about (0.3, 0.6) clipped to the square)
  double ed = 0;
  const int g = 2000;
  for (int i = 0; i < g; ++i)
    for (int jj = 0; jj < g; ++jj) {
      double x = (i + 0.5) / g, y = (jj + 0.5) / g;
      ed += ((x - 0.3) * (x - 0.3) + (y - 0.6) * (y - 0.6) < 0.2 ? 1.0 : 0.3) * (1 + 0.3 * x);
    }
  ed /= double(g) * g;
  const double exact = ew * ed;
  test::MeanVar se_joint, se_padded;
  for (int p = 0; p < 600; ++p) {
    PixelKeys keys(9, p, 1);
    double sj = 0, sp = 0;
    for (uint32_t i = 0; i < 256; ++i) {
      Sampler s(keys, i);
      Vec2 a = s.joint_2d(4, 0, 0);
      sj += f(a, s.joint_2d(4, 1, 0));
      s.set_dimension(5);
      sp += f(a, s.next_2d());
    }
    se_joint.add((sj / 256 - exact) * (sj / 256 - exact));
    se_padded.add((sp / 256 - exact) * (sp / 256 - exact));
  }
  // Padded: the interaction alone is Var(w) Var(d) / 256 (plain Monte Carlo): its MSE sits
  // near that; joint: well below half of the padded MSE, beyond 4 standard errors of both.
  EXPECT_LT(se_joint.mean + 4 * se_joint.std_error(), 0.5 * (se_padded.mean - 4 * se_padded.std_error()))
      << "joint " << se_joint.mean << " padded " << se_padded.mean;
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
