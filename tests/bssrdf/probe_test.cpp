// Probe sampling and weights: the sampled geometry, chi-square of the hits on a plane
// against probe_pdf, E[sum 1/pdf] = area inside the sphere, unbiasedness against an
// independent reference on a plane, a sphere, a slab and a box corner for every option,
// the weighted reservoir, and the variance ratios behind the claims of King et al. 2013.
#include "shading/bssrdf/probe.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <cstdio>
#include <numbers>
#include <string>

#include "tests/bssrdf/probe_shapes.h"
#include "tests/bssrdf/test_profiles.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

using test::MeanVar;

constexpr double kSigmas = 4;  // margin in standard errors for the estimator checks

// ---- the sampled segment -------------------------------------------------------------------

TEST(SampleProbe, SegmentIsAChordParallelToTheAxis) {
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Frame f = Frame::from_normal(normalize(Vec3(0.2f, -0.5f, 1.0f)));
  Vec3 xo(0.3f, -1.0f, 2.0f);
  Pcg32 rng(3);
  int axis_count[3] = {0, 0, 0};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    auto s = sample_probe(xo, f, p, rng.uniform(), rng.uniform());
    ASSERT_TRUE(s);
    ++axis_count[s->axis];
    Vec3 axis = frame_axis(f, s->axis), mid = (s->start + s->end) * 0.5f, d = s->start - s->end;
    EXPECT_NEAR(length(cross(d, axis)), 0, 1e-5f * R);
    EXPECT_NEAR(dot(mid - xo, axis), 0, 1e-5f * R);       // the disk plane
    EXPECT_NEAR(length(mid - xo), s->radius, 1e-5f * R);  // at the radius
    EXPECT_NEAR(length(s->start - xo), R, 1e-5f * R);     // on the sphere
    EXPECT_NEAR(length(s->end - xo), R, 1e-5f * R);
    EXPECT_LE(s->radius, p.channels[s->channel].lobes[s->lobe].lobe.rmax());  // own truncation
  }
  // Axis frequencies 1/4, 1/4, 1/2 within 4 binomial standard errors.
  double want[3] = {0.25, 0.25, 0.5};
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(axis_count[a] / double(n), want[a], 4 * std::sqrt(want[a] * (1 - want[a]) / n));
}

TEST(SampleProbe, NormalProbabilitySetsTheAxisFrequenciesAndKeepsTheRescaledNumber) {
  RgbProfile p = test::three_lobe_profile();
  Frame f;
  for (float pn : {ProbeOptions::kSeedNormalProbability, 0.75f, ProbeOptions::kMaterialNormalProbability, 0.2f}) {
    ProbeOptions o;
    o.normal_probability = pn;
    double want[3] = {0.5 * (1 - pn), 0.5 * (1 - pn), pn};
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(axis_probability(a, o), float(want[a])) << pn;
    Pcg32 rng(11);
    int count[3] = {0, 0, 0};
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
      auto s = sample_probe(Vec3(0), f, p, rng.uniform(), rng.uniform(), o);
      ASSERT_TRUE(s);
      ++count[s->axis];
    }
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(count[a] / double(n), want[a], 4 * std::sqrt(want[a] * (1 - want[a]) / n)) << pn << " axis " << a;
    // The number left after the axis is the same for each axis: u1 at the same relative
    // position inside the three intervals gives the same channel and lobe, and the same
    // radius where the axis's leaves start at an even leaf (axes 0 and 2: 9 leaves per axis),
    // the mirrored one (the lobe's CDF at 1 - the other's) where they start at an odd one.
    double lo[3] = {0, want[0], want[0] + want[1]};
    ProbeOptions normal = o;
    normal.axes = ProbeAxes::normal;
    auto ref = sample_probe(Vec3(0), f, p, 0.4f, 0.3f, normal);
    ASSERT_TRUE(ref);
    const Lobe& lobe = p.channels[ref->channel].lobes[ref->lobe].lobe;
    for (int a = 0; a < 3; ++a) {
      auto s = sample_probe(Vec3(0), f, p, float(lo[a] + 0.4 * want[a]), 0.3f, o);
      ASSERT_TRUE(s);
      EXPECT_EQ(s->axis, a) << pn;
      EXPECT_EQ(s->channel, ref->channel) << pn << " axis " << a;
      EXPECT_EQ(s->lobe, ref->lobe) << pn << " axis " << a;
      if (a == 1)
        EXPECT_NEAR(lobe.cdf(s->radius), 1 - lobe.cdf(ref->radius), 1e-3) << pn;
      else
        EXPECT_NEAR(s->radius, ref->radius, 1e-4f * ref->radius) << pn << " axis " << a;
    }
  }
  // The seed's values through the old signature.
  EXPECT_EQ(axis_probability(0, ProbeAxes::mis), 0.25f);
  EXPECT_EQ(axis_probability(2, ProbeAxes::mis), 0.5f);
}

TEST(SampleProbe, AdaptiveNormalProbabilityFollowsTheCurvatureAtTheProfilesScale) {
  RgbProfile p = test::three_lobe_profile();
  ProbeOptions fixed;
  fixed.normal_probability = 0.6f;
  EXPECT_EQ(normal_probability_at(fixed, profile_r75(p), 100.0f), 0.6f);  // not adaptive: the option itself
  ProbeOptions o;
  o.adaptive_normal_probability = true;
  float r75 = 0;
  for (int c = 0; c < 3; ++c) {
    const ChannelProfile& ch = p.channels[c];
    const Lobe& widest = ch.lobes[ch.widest()].lobe;
    r75 = std::max(r75, widest.sample_radius(0.75f));
    EXPECT_NEAR(widest.cdf(widest.sample_radius(0.75f)), 0.75, 1e-3);
  }
  EXPECT_EQ(profile_r75(p), r75);
  EXPECT_FLOAT_EQ(normal_probability_at(o, r75, 0), 11.0f / 12);            // flat
  EXPECT_FLOAT_EQ(normal_probability_at(o, r75, 0.5f / r75), 0.5f);         // half a radian across r75
  EXPECT_FLOAT_EQ(normal_probability_at(o, r75, 100 / r75), 0.5f);          // never below the seed's 1/2
  EXPECT_NEAR(normal_probability_at(o, r75, 0.25f / r75), 0.75f, 1e-5f);    // in between: 1 - curvature r75
  EXPECT_FLOAT_EQ(normal_probability_at(o, r75, std::numeric_limits<float>::infinity()), 0.5f);
  EXPECT_EQ(normal_probability_at(o, r75, -1), o.normal_probability);  // unknown (no normals): the number
}

TEST(SampleProbe, OneNumberIsReusedForAxisChannelLobeAndRadius) {
  RgbProfile p = test::three_lobe_profile();
  Frame f;
  // u1 = 0.1 (axis u), 0.35 (axis v) and 0.7 (axis n) all rescale to 0.4 for what follows:
  // the same channel and lobe; the same radius for u and n, whose 9 (channel, lobe) leaves
  // start at leaf 0 and 18; mirrored in its lobe for v, whose leaves start at leaf 9 (odd).
  auto a = sample_probe(Vec3(0), f, p, 0.1f, 0.3f), b = sample_probe(Vec3(0), f, p, 0.35f, 0.3f),
       c = sample_probe(Vec3(0), f, p, 0.7f, 0.3f);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->axis, 0);
  EXPECT_EQ(b->axis, 1);
  EXPECT_EQ(c->axis, 2);
  EXPECT_EQ(a->channel, c->channel);
  EXPECT_EQ(b->channel, c->channel);
  EXPECT_EQ(a->lobe, c->lobe);
  EXPECT_EQ(b->lobe, c->lobe);
  EXPECT_NEAR(a->radius, c->radius, 1e-6f);
  const Lobe& lobe = p.channels[c->channel].lobes[c->lobe].lobe;
  EXPECT_NEAR(lobe.cdf(b->radius), 1 - lobe.cdf(c->radius), 1e-3);
  // Normal-only keeps the whole of u1 for the channel.
  ProbeOptions normal;
  normal.axes = ProbeAxes::normal;
  auto d = sample_probe(Vec3(0), f, p, 0.4f, 0.3f, normal);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->axis, 2);
  EXPECT_EQ(d->channel, c->channel);
  EXPECT_NEAR(d->radius, c->radius, 1e-6f);
  // Nothing to sample without an active channel.
  RgbProfile black = p;
  black.albedo = Rgb(0);
  EXPECT_FALSE(sample_probe(Vec3(0), f, black, 0.5f, 0.5f));
  EXPECT_EQ(probe_pdf(Vec3(0), f, black, Vec3(0.1f, 0, 0), Vec3(0, 0, 1)), 0.0f);
}

TEST(SampleProbe, MirroredNestingKeepsTheRadiusContinuousAcrossEveryCut) {
  // u1 swept evenly: it is cut into consecutive leaves, one per (axis, channel, lobe) in
  // lexicographic order; inside a leaf the radius's lobe CDF rises with u1 on even leaves and
  // falls on odd ones, so that at every cut both sides sit at the same end of their lobes
  // (CDF both near 0 or both near 1). With the radius's number restarting at 0 in each leaf
  // (no mirroring) every cut would put a CDF near 1 next to one near 0.
  Frame f;
  for (const auto& [name, profile] : test::named_profiles()) {
    for (ProbeAxes axes : {ProbeAxes::mis, ProbeAxes::normal}) {
      for (LobeSampling lobes : {LobeSampling::mis, LobeSampling::widest}) {
        RgbProfile p = profile;
        p.channel_weight = spread_channel_weights(p);
        ProbeOptions o;
        o.axes = axes;
        o.lobes = lobes;
        o.normal_probability = 0.8f;
        const int n = 200000;
        int leaf = -1, cuts = 0, wrong_way = 0;
        std::array<int, 3> key{-1, -1, -1};
        double prev_cdf = 0, prev_tol = 1, cur_tol = 1;
        float prev_u = 0;
        for (int i = 0; i < n; ++i) {
          float u = (float(i) + 0.5f) / n;
          auto s = sample_probe(Vec3(0), f, p, u, 0.5f, o);
          if (!s) continue;  // r at the sphere's radius (a measure-zero end of a leaf)
          const Lobe& lobe = p.channels[s->channel].lobes[s->lobe].lobe;
          double cdf = lobe.cdf(s->radius);
          std::array<int, 3> k{s->axis, s->channel, s->lobe};
          if (k != key) {
            ASSERT_TRUE(leaf < 0 || k > key) << name << ": leaves out of lexicographic order at u1 " << u;
            // Each side of a cut is at most one sweep step from its leaf's end: one step is
            // 1/(n width) of the leaf's CDF, width = the leaf's probability.
            const double width = double(axis_probability(s->axis, o)) * channel_probability(p, s->channel) *
                                 lobe_probability(p, s->channel, s->lobe, lobes);
            const double tol = 1.0 / (n * width);
            if (leaf >= 0 && tol < 0.1 && prev_tol < 0.1) {
              ++cuts;
              const bool both_low = prev_cdf <= prev_tol && cdf <= tol;
              const bool both_high = prev_cdf >= 1 - prev_tol && cdf >= 1 - tol;
              EXPECT_TRUE(both_low || both_high) << name << ": cut at u1 " << prev_u << ".." << u << ", lobe CDF "
                                                 << prev_cdf << " then " << cdf;
            }
            cur_tol = tol;
            ++leaf;
            key = k;
          } else {
            // monotone inside a leaf, rising on even leaves, falling on odd ones
            if (leaf % 2 == 0 ? cdf < prev_cdf - 1e-6 : cdf > prev_cdf + 1e-6) ++wrong_way;
          }
          prev_cdf = cdf;
          prev_tol = cur_tol;
          prev_u = u;
        }
        EXPECT_GT(cuts, 0) << name;
        EXPECT_EQ(wrong_way, 0) << name << ": steps against their leaf's direction";
      }
    }
  }
}

TEST(SampleProbe, ChannelWeightsSetTheChannelFrequencies) {
  // u1 swept evenly with normal axes: each channel takes exactly its channel_probability of
  // the sweep (to the sweep's resolution), with uniform weights and with spread ones.
  RgbProfile p = test::three_lobe_profile();
  ProbeOptions normal;
  normal.axes = ProbeAxes::normal;
  Frame f;
  for (Rgb w : {Rgb(1, 1, 1), spread_channel_weights(p), Rgb(4, 1, 0.5f)}) {
    p.channel_weight = w;
    float sum = 0;
    for (int c = 0; c < 3; ++c) sum += channel_probability(p, c);
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
    const int n = 100000;
    int count[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      auto seg = sample_probe(Vec3(0), f, p, (float(i) + 0.5f) / n, 0.5f, normal);
      if (seg) ++count[seg->channel];
    }
    int total = count[0] + count[1] + count[2];
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(double(count[c]) / total, channel_probability(p, c), 2.0 / n) << "channel " << c;
  }
}

TEST(ChannelWeights, SpreadFollowsTheRadiiAndFallsBackToUniform) {
  // Skin-like radii 1 : 0.2 : 0.1 (one Burley lobe each): weights (rmax_c / rmax)^0.4.
  RgbProfile skin = make_burley_profile(Rgb(0.8f), Rgb(1.0f, 0.2f, 0.1f), 1.0f);
  Rgb w = spread_channel_weights(skin);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(w[c], std::pow(skin.channels[c].rmax() / skin.rmax(), 0.4f), 1e-5f) << c;
  EXPECT_FLOAT_EQ(w[0], 1.0f);
  skin.channel_weight = w;
  EXPECT_GT(channel_probability(skin, 0), 0.5f);  // about 0.52 / 0.27 / 0.21
  EXPECT_LT(channel_probability(skin, 2), channel_probability(skin, 1));
  // Equal radii: equal weights, uniform probabilities.
  RgbProfile grey = make_burley_profile(Rgb(0.8f), Rgb(0.5f), 1.0f);
  grey.channel_weight = spread_channel_weights(grey);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(channel_probability(grey, c), 1.0f / 3, 1e-6f);
  // An inactive channel: weight and probability 0, the others renormalized.
  RgbProfile two = make_burley_profile(Rgb(0.8f, 0.0f, 0.8f), Rgb(1.0f, 0.2f, 0.1f), 1.0f);
  two.channel_weight = spread_channel_weights(two);
  EXPECT_EQ(two.channel_weight[1], 0.0f);
  EXPECT_EQ(channel_probability(two, 1), 0.0f);
  EXPECT_NEAR(channel_probability(two, 0) + channel_probability(two, 2), 1.0f, 1e-6f);
  // A zero or non-finite weight of an active channel would starve it: uniform instead.
  for (float bad : {0.0f, -1.0f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
    RgbProfile q = skin;
    q.channel_weight = Rgb(1, bad, 1);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(channel_probability(q, c), 1.0f / 3, 1e-6f) << bad;
  }
}

TEST(SampleProbe, WidestSamplesOnlyTheWidestLobe) {
  RgbProfile p = test::three_lobe_profile();
  ProbeOptions o;
  o.lobes = LobeSampling::widest;
  Pcg32 rng(9);
  for (int i = 0; i < 10000; ++i) {
    auto s = sample_probe(Vec3(0), Frame(), p, rng.uniform(), rng.uniform(), o);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->lobe, p.channels[s->channel].widest());
  }
  EXPECT_EQ(p.channels[0].widest(), 2);  // red: Burley
  EXPECT_EQ(p.channels[1].widest(), 1);  // green: Gaussian
  EXPECT_EQ(lobe_probability(p, 1, 0, LobeSampling::widest), 0.0f);
}

// ---- chi-square of the hits on a plane ------------------------------------------------------

// Hits of probes from xo = 0 on the plane z = 0, in polar coordinates (rho / Rmax, phi).
test::Chi2Result plane_chi2(const Frame& frame, const std::function<double(Vec3)>& claimed_pdf, uint64_t seed) {
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  auto plane = test::make_plane();
  std::vector<test::SurfaceHit> hits;
  test::PointSampler sampler = [&](Pcg32& rng) -> std::optional<Vec2> {
    float u1 = rng.uniform(), u2 = rng.uniform();
    auto s = sample_probe(Vec3(0), frame, p, u1, u2);
    if (!s) return std::nullopt;
    hits.clear();
    plane->intersect(s->start, s->end, hits);
    if (hits.empty()) return std::nullopt;
    Vec3 x = hits[0].p;
    double phi = std::atan2(double(x.y), double(x.x));
    if (phi < 0) phi += 2 * std::numbers::pi;
    return Vec2(float(std::hypot(x.x, x.y) / R), float(phi));
  };
  test::PointPdf pdf = [&](double x, double phi) {
    Vec3 xi(float(R * x * std::cos(phi)), float(R * x * std::sin(phi)), 0.0f);
    return claimed_pdf(xi) * double(R) * R * x;  // dA = R^2 x dx dphi
  };
  test::Chi2Options o;
  o.x_bins = 21;
  o.y_bins = 21;
  o.sample_count = 1000000;
  o.seed = seed;
  o.test_count = test::kChi2TestCount;
  o.cell_tolerance = 1e-7;
  return test::chi2_test_2d(sampler, pdf, test::Rect{0, 1, 0, 2 * std::numbers::pi}, o);
}

TEST(ProbePdf, PlaneHitsFollowProbePdf) {
  RgbProfile p = test::three_lobe_profile();
  for (Frame f : {Frame::from_normal(Vec3(0, 0, 1)), Frame::from_normal(normalize(Vec3(0.4f, -0.3f, 1.0f)))}) {
    auto pdf = [&](Vec3 xi) { return double(probe_pdf(Vec3(0), f, p, xi, Vec3(0, 0, 1))); };
    test::Chi2Result r = plane_chi2(f, pdf, 21);
    EXPECT_FALSE(r.reject) << r.message << " p=" << r.p_value << " n=(" << f.n.x << "," << f.n.y << "," << f.n.z << ")";
    std::printf("[ plane chi2 ] n.z=%.3f: hit mass %.4f, dof %d, p = %.3g\n", f.n.z, r.pdf_integral, r.dof, r.p_value);
  }
}

TEST(ProbePdf, PlaneChiSquareRejectsWrongAxisProbabilities) {
  // A plausible bug: the pdf written with p_axis = 1/3 for every axis.
  RgbProfile p = test::three_lobe_profile();
  Frame f = Frame::from_normal(normalize(Vec3(0.4f, -0.3f, 1.0f)));
  auto wrong = [&](Vec3 xi) {
    double sum = 0;
    for (int a = 0; a < 3; ++a)
      sum += probe_disk_density(Vec3(0), f, p, xi, a) / 3.0 * std::abs(dot(frame_axis(f, a), Vec3(0, 0, 1)));
    return sum;
  };
  test::Chi2Result r = plane_chi2(f, wrong, 22);
  EXPECT_TRUE(r.reject) << "a wrong pdf passed: p=" << r.p_value;
}

// ---- estimators on analytic shapes ----------------------------------------------------------

struct Scene {
  std::string name;
  std::unique_ptr<test::Shape> shape;
  Vec3 xo;
  Frame frame;
};

Scene make_scene(const std::string& name, float R) {
  if (name == "plane") return {name, test::make_plane(), Vec3(0), Frame::from_normal(Vec3(0, 0, 1))};
  if (name == "sphere")
    return {name, std::make_unique<test::Sphere>(Vec3(0, 0, -R), R), Vec3(0), Frame::from_normal(Vec3(0, 0, 1))};
  if (name == "tiny_sphere")
    return {name, std::make_unique<test::Sphere>(Vec3(0, 0, -0.05f * R), 0.05f * R), Vec3(0),
            Frame::from_normal(Vec3(0, 0, 1))};
  if (name == "small_sphere")
    return {name, std::make_unique<test::Sphere>(Vec3(0, 0, -0.3f * R), 0.3f * R), Vec3(0),
            Frame::from_normal(Vec3(0, 0, 1))};
  if (name == "slab") return {name, test::make_slab(0.4 * R), Vec3(0), Frame::from_normal(Vec3(0, 0, 1))};
  if (name == "box_near_wall")
    return {name, test::make_box_corner(), Vec3(-0.02f * R, -0.4f * R, 0),
            Frame::from_normal(normalize(Vec3(0.3f, 0.25f, 1.0f)))};
  Vec3 xo(-0.25f * R, -0.4f * R, 0);
  // why tilted: with n = +z exactly the walls are parallel to n and normal-only probing
  // can never reach them (see NormalOnlyMissesWallsParallelToN); a bumped shading normal
  // makes every face visible to every mode, which the unbiasedness checks need.
  if (name == "box_corner")
    return {name, test::make_box_corner(), xo, Frame::from_normal(normalize(Vec3(0.3f, 0.25f, 1.0f)))};
  return {name, test::make_box_corner(), xo, Frame::from_normal(Vec3(0, 0, 1))};  // box_corner_geometric
}

// The smooth test function f of the integral of R f over the surface.
double test_function(Vec3 x, Vec3 xo, float R) { return 1 + 0.5 * (x.x - xo.x) / R + 0.25 * (x.z - xo.z) / R; }

struct Estimates {
  MeanVar area;                // sum over hits of the hit weight (1/pdf for balance)
  std::array<MeanVar, 3> all;  // sum over hits of R_c f weight
  std::array<MeanVar, 3> one;  // one hit by the reservoir, divided by its probability
  MeanVar all_sum;             // all, summed over channels (for the variance figures)
};

Estimates run_probes(const Scene& s, const RgbProfile& p, const ProbeOptions& o, int64_t n, uint64_t seed) {
  Estimates e;
  Pcg32 rng(seed);
  float R = p.rmax();
  std::vector<test::SurfaceHit> hits;
  std::vector<float> weights;
  std::vector<std::array<double, 3>> contrib;
  for (int64_t i = 0; i < n; ++i) {
    float u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    double area = 0;
    std::array<double, 3> all{0, 0, 0}, one{0, 0, 0};
    if (auto seg = sample_probe(s.xo, s.frame, p, u1, u2, o)) {
      hits.clear();
      weights.clear();
      contrib.clear();
      s.shape->intersect(seg->start, seg->end, hits);
      for (const test::SurfaceHit& h : hits) {
        double w = probe_hit_weight(s.xo, s.frame, p, *seg, h.p, h.n, o);
        Rgb Rd = p.eval(length(h.p - s.xo));
        double f = test_function(h.p, s.xo, R);
        area += w;
        std::array<double, 3> c{Rd.r * f * w, Rd.g * f * w, Rd.b * f * w};
        for (int k = 0; k < 3; ++k) all[k] += c[k];
        // The reservoir sees what the renderer knows before lighting: R times the weight.
        weights.push_back(float((Rd.r + Rd.g + Rd.b) * w));
        contrib.push_back(c);
      }
      if (auto pick = choose_hit(weights, u3))
        for (int k = 0; k < 3; ++k) one[k] = contrib[pick->index][k] / pick->probability;
    }
    e.area.add(area);
    for (int k = 0; k < 3; ++k) {
      e.all[k].add(all[k]);
      e.one[k].add(one[k]);
    }
    e.all_sum.add(all[0] + all[1] + all[2]);
  }
  return e;
}

std::array<MeanVar, 3> reference(const Scene& s, const RgbProfile& p, int64_t n, uint64_t seed) {
  std::array<MeanVar, 3> ref;
  Pcg32 rng(seed);
  float R = p.rmax();
  test::Integrand g = [&](Vec3 x, Vec3) {
    Rgb Rd = p.eval(length(x - s.xo));
    double f = test_function(x, s.xo, R);
    return std::array<double, 3>{Rd.r * f, Rd.g * f, Rd.b * f};
  };
  for (int64_t i = 0; i < n; ++i) {
    std::array<double, 3> v{0, 0, 0};
    s.shape->reference_sample(s.xo, R, rng, g, v);
    for (int k = 0; k < 3; ++k) ref[k].add(v[k]);
  }
  return ref;
}

// |estimate - truth| within kSigmas combined standard errors.
::testing::AssertionResult agrees(const MeanVar& est, double truth, double truth_se) {
  double se = std::sqrt(est.std_error() * est.std_error() + truth_se * truth_se);
  double dev = std::abs(est.mean - truth);
  if (dev <= kSigmas * se) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "estimate " << est.mean << " vs " << truth << ": " << dev / se
                                       << " standard errors (se " << se << ")";
}

const char* name_of(ProbeAxes a) { return a == ProbeAxes::mis ? "axes=mis" : "axes=normal"; }
const char* name_of(LobeSampling l) { return l == LobeSampling::mis ? "lobes=mis" : "lobes=widest"; }

// E[sum 1/pdf] against the area inside the sphere, and every channel's estimate, with all
// hits shaded and with one chosen, against the reference.
void expect_area_and_reference(const Estimates& e, double area, const std::array<MeanVar, 3>& ref,
                               const std::string& what) {
  EXPECT_TRUE(agrees(e.area, area, 0)) << what << ": E[sum 1/pdf] against the area " << area;
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(agrees(e.all[c], ref[c].mean, ref[c].std_error())) << what << " hits=all channel " << c;
    EXPECT_TRUE(agrees(e.one[c], ref[c].mean, ref[c].std_error())) << what << " hits=one channel " << c;
  }
}

class ProbeEstimators : public ::testing::TestWithParam<std::string> {};

TEST_P(ProbeEstimators, AreaAndUnbiasedForEveryOption) {
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene(GetParam(), R);
  double area = s.shape->area_in_ball(s.xo, R);
  RgbProfile rim_profile = test::rim_heavy_profile();
  double rim_area = s.shape->area_in_ball(s.xo, rim_profile.rmax());
  std::array<MeanVar, 3> ref = reference(s, p, 1000000, 101);
  const int64_t n = 300000;
  double var[2][2] = {};
  uint64_t seed = 1000;
  for (ProbeAxes axes : {ProbeAxes::mis, ProbeAxes::normal})
    for (LobeSampling lobes : {LobeSampling::mis, LobeSampling::widest})
      for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power}) {
        // why: the power heuristic is checked once, with both MIS modes on.
        if (h == MisHeuristic::power && (axes != ProbeAxes::mis || lobes != LobeSampling::mis)) continue;
        ProbeOptions o{axes, lobes, h, ProbeHits::all};
        std::string what =
            s.name + " " + name_of(axes) + " " + name_of(lobes) + (h == MisHeuristic::power ? " power" : " balance");
        Estimates e = run_probes(s, p, o, n, seed++);
        expect_area_and_reference(e, area, ref, what);
        // The same check where the pdf's rim is well sampled (tighter standard error).
        Estimates rim = run_probes(s, rim_profile, o, n, seed++);
        EXPECT_TRUE(agrees(rim.area, rim_area, 0)) << what << ": rim-heavy profile, E[sum 1/pdf] against " << rim_area;
        std::printf("  %-44s E[sum 1/pdf] se %.1f%% (rim-heavy %.1f%%), R f se %.2f%%, reference se %.2f%%\n",
                    what.c_str(), 100 * e.area.std_error() / area, 100 * rim.area.std_error() / rim_area,
                    100 * e.all[0].std_error() / ref[0].mean, 100 * ref[0].std_error() / ref[0].mean);
        if (h == MisHeuristic::balance)
          var[axes == ProbeAxes::normal][lobes == LobeSampling::widest] = e.all_sum.variance();
      }
  std::printf(
      "[ variance ] %-10s  normal/mis axes = %7.3f   widest/mis lobes = %7.3f   (per probe, R f summed over "
      "channels)\n",
      s.name.c_str(), var[1][0] / var[0][0], var[0][1] / var[0][0]);
}

TEST_P(ProbeEstimators, AreaAndUnbiasedForOtherNormalProbabilities) {
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene(GetParam(), R);
  double area = s.shape->area_in_ball(s.xo, R);
  std::array<MeanVar, 3> ref = reference(s, p, 1000000, 202);
  uint64_t seed = 2000;
  for (float pn : {0.75f, ProbeOptions::kMaterialNormalProbability, 0.2f})
    for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power}) {
      ProbeOptions o;
      o.normal_probability = pn;
      o.heuristic = h;
      std::string what = s.name + " p_n " + std::to_string(pn) + (h == MisHeuristic::power ? " power" : " balance");
      Estimates e = run_probes(s, p, o, 300000, seed++);
      expect_area_and_reference(e, area, ref, what);
    }
}

TEST_P(ProbeEstimators, AreaAndUnbiasedWithChannelWeights) {
  // Channels chosen by weight (spread, and a far-from-uniform one): the densities carry the
  // same probabilities, so E[sum 1/pdf] is the area and every channel agrees with the reference.
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene(GetParam(), R);
  double area = s.shape->area_in_ball(s.xo, R);
  std::array<MeanVar, 3> ref = reference(s, p, 1000000, 303);
  uint64_t seed = 3000;
  for (Rgb w : {spread_channel_weights(p), Rgb(4, 1, 0.5f)})
    for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power}) {
      RgbProfile pw = p;
      pw.channel_weight = w;
      ProbeOptions o;
      o.heuristic = h;
      std::string what = s.name + " weights " + std::to_string(w.r) + "," + std::to_string(w.g) + "," +
                         std::to_string(w.b) + (h == MisHeuristic::power ? " power" : " balance");
      Estimates e = run_probes(s, pw, o, 300000, seed++);
      expect_area_and_reference(e, area, ref, what);
    }
}

// `each` channels: one probe per active channel, each channel's estimate from its own probe's
// hits (within its own sphere), and the every-channel weight of the continuation over the
// hits of all of them.
struct ChannelEstimates {
  std::array<MeanVar, 3> area;  // sum over channel c's hits of its weight
  std::array<MeanVar, 3> own;   // sum over channel c's hits of R_c f weight
  MeanVar all_area;             // sum over every channel's hits of the every-channel weight
  std::array<MeanVar, 3> all;   // sum over every channel's hits of R_c f every-channel weight
  std::array<MeanVar, 3> one;   // one hit of all, chosen by its every-channel weight
};

ChannelEstimates run_channel_probes(const Scene& s, const RgbProfile& p, const ProbeOptions& o, int64_t n,
                                    uint64_t seed) {
  ChannelEstimates e;
  Pcg32 rng(seed);
  float R = p.rmax();
  std::vector<test::SurfaceHit> hits;
  std::vector<float> weights;
  std::vector<std::array<double, 3>> contrib;
  for (int64_t i = 0; i < n; ++i) {
    std::array<double, 3> area{0, 0, 0}, own{0, 0, 0}, all{0, 0, 0}, one{0, 0, 0};
    double all_area = 0;
    weights.clear();
    contrib.clear();
    for (int c = 0; c < 3; ++c) {
      float u1 = rng.uniform(), u2 = rng.uniform();
      if (!p.active(c)) continue;
      auto seg = sample_probe(s.xo, s.frame, p, u1, u2, o, c);
      if (!seg) continue;
      EXPECT_EQ(seg->channel, c);
      EXPECT_NEAR(length(seg->start - s.xo), p.channels[c].rmax(), 1e-4f * R);  // the channel's own sphere
      hits.clear();
      s.shape->intersect(seg->start, seg->end, hits);
      for (const test::SurfaceHit& h : hits) {
        double w = probe_hit_weight(s.xo, s.frame, p, *seg, h.p, h.n, o);
        double wa = probe_all_channels_weight(s.xo, s.frame, p, h.p, h.n, o);
        Rgb Rd = p.eval(length(h.p - s.xo));
        double f = test_function(h.p, s.xo, R);
        area[c] += w;
        own[c] += Rd[c] * f * w;
        all_area += wa;
        std::array<double, 3> k{Rd.r * f * wa, Rd.g * f * wa, Rd.b * f * wa};
        for (int q = 0; q < 3; ++q) all[q] += k[q];
        weights.push_back(float(std::max({k[0], k[1], k[2]})));
        contrib.push_back(k);
      }
    }
    if (auto pick = choose_hit(weights, rng.uniform()))
      for (int q = 0; q < 3; ++q) one[q] = contrib[pick->index][q] / pick->probability;
    for (int c = 0; c < 3; ++c) {
      e.area[c].add(area[c]);
      e.own[c].add(own[c]);
      e.all[c].add(all[c]);
      e.one[c].add(one[c]);
    }
    e.all_area.add(all_area);
  }
  return e;
}

TEST_P(ProbeEstimators, AProbePerChannelIsUnbiasedForItsChannelAndForTheContinuation) {
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene(GetParam(), R);
  std::array<MeanVar, 3> ref = reference(s, p, 1000000, 303);
  uint64_t seed = 3000;
  // (`split` with `each`, a probe per axis and channel, is checked against the reference
  // estimator in renders: tests/render/subsurface_reference_test.cpp.)
  for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power}) {
    ProbeOptions o;
    o.heuristic = h;
    o.channels = ProbeChannels::each;
    std::string what = s.name + (h == MisHeuristic::power ? " power" : " balance") + " each";
    ChannelEstimates e = run_channel_probes(s, p, o, 300000, seed++);
    EXPECT_TRUE(agrees(e.all_area, s.shape->area_in_ball(s.xo, R), 0))
        << what << ": every-channel weights against the area in the widest sphere";
    for (int c = 0; c < 3; ++c) {
      if (h == MisHeuristic::balance) {
        EXPECT_TRUE(agrees(e.area[c], s.shape->area_in_ball(s.xo, p.channels[c].rmax()), 0))
            << what << ": channel " << c << "'s weights against the area in its own sphere";
      }
      EXPECT_TRUE(agrees(e.own[c], ref[c].mean, ref[c].std_error())) << what << " own channel " << c;
      EXPECT_TRUE(agrees(e.all[c], ref[c].mean, ref[c].std_error())) << what << " every-channel " << c;
      EXPECT_TRUE(agrees(e.one[c], ref[c].mean, ref[c].std_error())) << what << " one of all, channel " << c;
    }
  }
}

TEST(ProbeVariance, AProbePerChannelRemovesTheChannelWeightsOnAPlane) {
  // On a plane a channel's own probe weighs each hit by exactly R_c / pdf_c = 1 (times the
  // axis factor 1 / p_n of the normal probes): with the normal axis alone the estimate of a
  // channel's plane integral has no variance left, where the colour MIS of `mis` weighs a hit
  // by R_c(r) / mean_c' R_c'(r).
  RgbProfile p = test::three_lobe_profile();
  Scene s = make_scene("plane", p.rmax());
  ProbeOptions mis;
  mis.axes = ProbeAxes::normal;
  ProbeOptions each = mis;
  each.channels = ProbeChannels::each;
  Pcg32 rng(77);
  std::vector<test::SurfaceHit> hits;
  std::array<MeanVar, 3> v_mis, v_each;
  for (int i = 0; i < 200000; ++i) {
    float u1 = rng.uniform(), u2 = rng.uniform();
    std::array<double, 3> a{0, 0, 0};
    if (auto seg = sample_probe(s.xo, s.frame, p, u1, u2, mis)) {
      hits.clear();
      s.shape->intersect(seg->start, seg->end, hits);
      for (const auto& h : hits) {
        Rgb Rd = p.eval(length(h.p - s.xo)) * probe_hit_weight(s.xo, s.frame, p, *seg, h.p, h.n, mis);
        for (int c = 0; c < 3; ++c) a[c] += Rd[c] / p.albedo[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      v_mis[c].add(a[c]);
      double b = 0;
      if (auto seg = sample_probe(s.xo, s.frame, p, u1, u2, each, c)) {
        hits.clear();
        s.shape->intersect(seg->start, seg->end, hits);
        for (const auto& h : hits)
          b += p.eval(length(h.p - s.xo))[c] / p.albedo[c] * probe_hit_weight(s.xo, s.frame, p, *seg, h.p, h.n, each);
      }
      v_each[c].add(b);
    }
  }
  for (int c = 0; c < 3; ++c) {
    // Both estimate the kept fraction of the plane integral (just under 1).
    EXPECT_NEAR(v_each[c].mean, v_mis[c].mean, 4 * v_mis[c].std_error()) << "channel " << c;
    EXPECT_LT(v_each[c].variance(), 1e-6) << "channel " << c;
    EXPECT_GT(v_mis[c].variance(), 0.01) << "channel " << c;
    std::printf("[ variance ] plane, normal axis, channel %d: mis %.4f, each %.2e\n", c, v_mis[c].variance(),
                v_each[c].variance());
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, ProbeEstimators, ::testing::Values("plane", "sphere", "slab", "box_corner"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(ProbeEstimatorsNegative, NormalOnlyMissesWallsParallelToN) {
  // The motivation of King et al.'s axis MIS, and proof that the area check can fail: with the geometric
  // normal at a box corner the walls are parallel to n, so normal-only probes never reach
  // them and E[sum 1/pdf] falls short of the area; the axis MIS recovers it.
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene("box_corner_geometric", R);
  double area = s.shape->area_in_ball(s.xo, R);
  Estimates mis = run_probes(s, p, ProbeOptions{}, 200000, 7);
  EXPECT_TRUE(agrees(mis.area, area, 0));
  ProbeOptions o;
  o.axes = ProbeAxes::normal;
  Estimates normal = run_probes(s, p, o, 200000, 8);
  EXPECT_FALSE(agrees(normal.area, area, 0)) << "normal-only found the walls";
  std::printf("[ box corner, geometric n ] area %.4f: mis %.4f +- %.4f, normal-only %.4f +- %.4f\n", area,
              mis.area.mean, mis.area.std_error(), normal.area.mean, normal.area.std_error());
}

TEST(ProbeEstimatorsNegative, AreaCheckRejectsAPdfWithoutTheCosine) {
  // A deliberately wrong pdf: the disk densities without |axis . ni|.
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  Scene s = make_scene("sphere", R);
  double area = s.shape->area_in_ball(s.xo, R);
  Pcg32 rng(77);
  MeanVar wrong, right;
  std::vector<test::SurfaceHit> hits;
  for (int i = 0; i < 200000; ++i) {
    float u1 = rng.uniform(), u2 = rng.uniform();
    double w = 0, r = 0;
    if (auto seg = sample_probe(s.xo, s.frame, p, u1, u2)) {
      hits.clear();
      s.shape->intersect(seg->start, seg->end, hits);
      for (const auto& h : hits) {
        double bad = 0;
        for (int a = 0; a < 3; ++a)
          bad += axis_probability(a, ProbeAxes::mis) * probe_disk_density(s.xo, s.frame, p, h.p, a);
        w += bad > 0 ? 1 / bad : 0;
        r += 1 / double(probe_pdf(s.xo, s.frame, p, h.p, h.n));
      }
    }
    wrong.add(w);
    right.add(r);
  }
  EXPECT_TRUE(agrees(right, area, 0));
  EXPECT_FALSE(agrees(wrong, area, 0)) << "the pdf without the cosine passed";
}

// ---- King et al.'s comparisons as variance ratios --------------------------------------------

TEST(ProbeVariance, SeedComparisons) {
  // Variance per probe of the estimate of sum_c integral R_c f dA, same probe count for
  // every mode. Printed for the reader; the assertions are King et al.'s claims where
  // they are not marginal: lobe MIS beats the widest lobe alone, normal-only probing wins
  // on flat ground and loses where much of the profile's mass lies on steep surfaces.
  RgbProfile p = test::three_lobe_profile();
  float R = p.rmax();
  const int64_t n = 200000;
  std::printf("[ variance ] %-14s %12s %12s %14s %14s\n", "shape", "normal/mis", "widest/mis", "one/all hits",
              "mean hits");
  for (const char* name : {"plane", "sphere", "small_sphere", "tiny_sphere", "slab", "box_corner", "box_near_wall"}) {
    Scene s = make_scene(name, R);
    ProbeOptions mis, normal, widest, one;
    normal.axes = ProbeAxes::normal;
    widest.lobes = LobeSampling::widest;
    Estimates e_mis = run_probes(s, p, mis, n, 500), e_normal = run_probes(s, p, normal, n, 501),
              e_widest = run_probes(s, p, widest, n, 502);
    MeanVar one_sum;
    double hits = 0;
    {
      // one vs all from the same probes: the channel sum of the one-hit estimate.
      Pcg32 rng(500);
      std::vector<test::SurfaceHit> h;
      for (int64_t i = 0; i < n; ++i) {
        float u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
        std::vector<float> w;
        std::vector<double> c;
        if (auto seg = sample_probe(s.xo, s.frame, p, u1, u2)) {
          h.clear();
          s.shape->intersect(seg->start, seg->end, h);
          for (const auto& x : h) {
            double hw = probe_hit_weight(s.xo, s.frame, p, *seg, x.p, x.n);
            Rgb Rd = p.eval(length(x.p - s.xo));
            w.push_back(float((Rd.r + Rd.g + Rd.b) * hw));
            c.push_back((Rd.r + Rd.g + Rd.b) * hw * test_function(x.p, s.xo, R));
          }
          hits += double(h.size());
        }
        auto pick = choose_hit(w, u3);
        one_sum.add(pick ? c[pick->index] / pick->probability : 0.0);
      }
    }
    double v = e_mis.all_sum.variance();
    double r_normal = e_normal.all_sum.variance() / v, r_widest = e_widest.all_sum.variance() / v;
    std::printf("[ variance ] %-14s %12.3f %12.3f %14.3f %14.3f\n", name, r_normal, r_widest, one_sum.variance() / v,
                hits / double(n));
    EXPECT_GT(r_widest, 1.0) << name;
    // why tiny_sphere: a sphere of radius ~d lies wholly inside the profile, so hits near
    // its equator (|n . ni| -> 0) carry weight; normal-only's variance there is infinite
    // (it diverges logarithmically) and any finite run shows it above MIS.
    if (std::string(name) == "plane") {
      EXPECT_LT(r_normal, 1.0);
    } else if (std::string(name) == "tiny_sphere") {
      EXPECT_GT(r_normal, 1.0);
    }
  }
}

// ---- one hit by the weighted reservoir ------------------------------------------------------

TEST(Reservoir, ChoosesInProportionToWeight) {
  std::vector<float> w{1.0f, 2.0f, 0.0f, 3.5f, 0.25f};
  double total = 6.75;
  std::vector<double> observed(w.size(), 0), expected(w.size(), 0);
  Pcg32 rng(5);
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    float u = rng.uniform();
    auto c = choose_hit(w, u);
    ASSERT_TRUE(c);
    EXPECT_FLOAT_EQ(c->probability, float(w[c->index] / total));
    EXPECT_EQ(choose_hit(w, u)->index, c->index);  // deterministic given u
    observed[c->index] += 1;
  }
  for (size_t k = 0; k < w.size(); ++k) expected[k] = n * w[k] / total;
  test::Chi2Result r = test::chi2_test_frequencies(observed, expected, 0.01);
  EXPECT_FALSE(r.reject) << r.message;
  EXPECT_EQ(observed[2], 0);
  std::vector<float> zeros{0.0f, 0.0f};
  EXPECT_FALSE(choose_hit(zeros, 0.3f));
  EXPECT_FALSE(choose_hit(std::span<const float>(), 0.3f));
}

}  // namespace
}  // namespace dermis
