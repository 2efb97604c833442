// Light selection: the rule for which lights next-event estimation samples, the three
// samplers' probabilities against closed forms, summing to one, and the frequencies of
// their choices against those probabilities (chi-square); the light BVH's importance and
// orientation bounds against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "src/core/sampler.h"
#include "src/render/light_sampler.h"
#include "tests/support/chi2.h"

namespace dermis {
namespace {

constexpr double kPiD = std::numbers::pi;

Light quad(Vec3 corner, Vec3 eu, Vec3 ev, float intensity, bool two_sided = false) {
  LightDesc d;
  d.type = LightType::Quad;
  d.corner = corner;
  d.edge_u = eu;
  d.edge_v = ev;
  d.intensity = intensity;
  d.two_sided = two_sided;
  return Light(d, nullptr);
}

Light sphere(Vec3 c, float r, float intensity) {
  LightDesc d;
  d.type = LightType::Sphere;
  d.center = c;
  d.radius = r;
  d.intensity = intensity;
  return Light(d, nullptr);
}

Light environment(float intensity) {
  LightDesc d;
  d.type = LightType::Environment;
  d.intensity = intensity;
  return Light(d, nullptr);
}

Light sun(Vec3 direction, float intensity, float angle = 0) {
  LightDesc d;
  d.type = LightType::Distant;
  d.direction = direction;
  d.intensity = intensity;
  d.angle_degrees = angle;
  return Light(d, nullptr);
}

/// A grid of small quads and spheres of varied power at height 2, facing down, with a
/// sun and a constant environment.
std::vector<Light> many_lights(int n) {
  std::vector<Light> v;
  Pcg32 rng(7);
  for (int i = 0; i < n; ++i) {
    float x = float(i % 10) - 4.5f, z = float(i / 10) - 4.5f;
    float power = 0.2f + 5 * rng.uniform();
    if (i % 3 == 0)
      v.push_back(sphere({x, 2, z}, 0.1f, power));
    else
      v.push_back(quad({x - 0.1f, 2, z - 0.1f}, {0.2f, 0, 0}, {0, 0, 0.2f}, power, i % 7 == 0));
  }
  v.push_back(sun({0.2f, -1, 0.1f}, 0.5f));
  v.push_back(environment(0.3f));
  return v;
}

TEST(LightSampler, ConstantEnvironmentIsLeftToBsdfSamplingUnlessAlone) {
  std::vector<Light> alone = {environment(1)};
  EXPECT_TRUE(nee_light(alone, 0));
  std::vector<Light> with_quad = {environment(1), quad({0, 2, 0}, {1, 0, 0}, {0, 0, 1}, 1)};
  EXPECT_FALSE(nee_light(with_quad, 0));
  EXPECT_TRUE(nee_light(with_quad, 1));
  std::vector<Light> with_sun = {sun({0, -1, 0}, 1), environment(1)};
  EXPECT_TRUE(nee_light(with_sun, 0));
  EXPECT_FALSE(nee_light(with_sun, 1));
  for (auto type : {LightSampling::Uniform, LightSampling::Power, LightSampling::Bvh}) {
    auto s = make_light_sampler(type, with_quad, 5);
    EXPECT_EQ(s->pmf({0, 0, 0}, {0, 1, 0}, 0), 0.0f) << light_sampling_name(type);
    EXPECT_EQ(s->pmf({0, 0, 0}, {0, 1, 0}, 1), 1.0f) << light_sampling_name(type);
    auto alone_s = make_light_sampler(type, alone, 5);
    EXPECT_EQ(alone_s->pmf({0, 0, 0}, {0, 1, 0}, 0), 1.0f) << light_sampling_name(type);
  }
}

TEST(LightSampler, UniformAndPowerMatchClosedForms) {
  std::vector<Light> v = {quad({0, 2, 0}, {1, 0, 0}, {0, 0, 2}, 3), sphere({2, 2, 0}, 0.5f, 2), sun({0, -1, 0}, 4),
                          environment(0.5f)};
  auto u = make_light_sampler(LightSampling::Uniform, v, 10);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(u->pmf({}, {}, i), 1.0f / 3);
  EXPECT_EQ(u->pmf({}, {}, 3), 0.0f);
  // Power: pi A L for the quad, 4 pi^2 r^2 L for the sphere, pi R^2 E for the sun.
  double R = 10;
  double P[3] = {kPiD * 2 * 3, 4 * kPiD * kPiD * 0.25 * 2, kPiD * R * R * 4};
  double sum = P[0] + P[1] + P[2];
  auto p = make_light_sampler(LightSampling::Power, v, float(R));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p->pmf({}, {}, i), P[i] / sum, 1e-6) << i;
  EXPECT_EQ(p->pmf({}, {}, 3), 0.0f);
}

TEST(LightBvh, OrientationMeasureAndImportanceMatchClosedForms) {
  // M_Omega: pi for a one-sided planar emitter, 4 pi for a sphere's normals.
  EXPECT_NEAR(orientation_measure(1, 0), kPiD, 1e-5);
  EXPECT_NEAR(orientation_measure(-1, 0), 4 * kPiD, 1e-5);
  // A single quad: on its axis far away its importance is phi / d^2 = L A / d^2 (the
  // irradiance it gives), and 0 behind it or below the receiver's horizon.
  Light q = quad({-0.5f, 4, -0.5f}, {1, 0, 0}, {0, 0, 1}, 2);  // faces -y
  LightBounds b = q.bounds();
  EXPECT_FLOAT_EQ(b.phi, 2.0f);
  EXPECT_NEAR(light_importance(b, {0, 0, 0}, {0, 1, 0}), 2.0 / 16, 1e-6);
  EXPECT_NEAR(light_importance(b, {0, 0, 0}, {}), 2.0 / 16, 1e-6);
  EXPECT_EQ(light_importance(b, {0, 8, 0}, {0, -1, 0}), 0.0f);                    // behind the emitting side
  EXPECT_EQ(light_importance(b, {0, 0, 0}, {0, -1, 0}), 0.0f);                    // the receiver faces away
  EXPECT_GT(light_importance(b, {0, 0, 0}, normalize(Vec3{1, 0.05f, 0})), 0.0f);  // grazing
  // A sphere emits in every direction: pi r^2 L / d^2 from anywhere.
  Light s = sphere({0, 0, 0}, 0.5f, 3);
  for (Vec3 p : {Vec3{0, 5, 0}, Vec3{-5, 0, 0}, Vec3{0, 0, 5}})
    EXPECT_NEAR(light_importance(s.bounds(), p, {}), kPiD * 0.25 * 3 / 25, 1e-6);
  // Near and inside the box the distance is clamped to its bounding radius.
  EXPECT_NEAR(light_importance(s.bounds(), {0, 0.1f, 0}, {}), kPiD * 0.25 * 3 / 0.75, 1e-5);
}

TEST(LightBvh, UnionOfBoundsContainsBoth) {
  Light a = quad({0, 2, 0}, {1, 0, 0}, {0, 0, 1}, 1);  // normal -y
  Light b = quad({3, 0, 0}, {0, 1, 0}, {0, 0, 1}, 2);  // normal +x
  LightBounds u = union_bounds(a.bounds(), b.bounds());
  EXPECT_FLOAT_EQ(u.phi, 3.0f);
  EXPECT_EQ(u.lo.x, 0.0f);
  EXPECT_EQ(u.hi.x, 3.0f);
  // A 90-degree pair: half-angle 45 degrees about the bisector.
  EXPECT_NEAR(u.cos_o, std::cos(kPiD / 4), 1e-5);
  EXPECT_NEAR(dot(u.axis, normalize(Vec3{1, -1, 0})), 1, 1e-5);
  // Opposite normals need the whole sphere... of half-angle 90 degrees about a
  // perpendicular.
  Light c = quad({0, -2, 0}, {0, 0, 1}, {1, 0, 0}, 1);  // normal +y
  LightBounds v = union_bounds(a.bounds(), c.bounds());
  EXPECT_NEAR(v.cos_o, 0, 1e-5);
  EXPECT_NEAR(dot(v.axis, Vec3{0, 1, 0}), 0, 1e-5);
}

TEST(LightBvh, TwoLightsSplitByTheirImportance) {
  std::vector<Light> v = {quad({-0.5f, 2, -0.5f}, {1, 0, 0}, {0, 0, 1}, 1),
                          quad({4.5f, 2, -0.5f}, {1, 0, 0}, {0, 0, 1}, 3)};
  auto s = make_light_sampler(LightSampling::Bvh, v, 10);
  Pcg32 rng(8);
  for (int i = 0; i < 50; ++i) {
    Vec3 p{rng.uniform() * 8 - 2, 0, rng.uniform() * 4 - 2};
    Vec3 n{0, 1, 0};
    double i0 = light_importance(v[0].bounds(), p, n), i1 = light_importance(v[1].bounds(), p, n);
    EXPECT_NEAR(s->pmf(p, n, 0), i0 / (i0 + i1), 1e-6);
    EXPECT_NEAR(s->pmf(p, n, 1), i1 / (i0 + i1), 1e-6);
  }
  // Under the first light it is the likelier choice though the second is 3x brighter.
  EXPECT_GT(s->pmf({0, 0, 0}, {0, 1, 0}, 0), 0.5f);
  EXPECT_GT(s->pmf({5, 0, 0}, {0, 1, 0}, 1), 0.9f);
}

/// Points and normals where the samplers are checked: above, between and below the grid.
std::vector<std::pair<Vec3, Vec3>> probe_points() {
  std::vector<std::pair<Vec3, Vec3>> pts;
  Pcg32 rng(9);
  for (int i = 0; i < 40; ++i) {
    Vec3 p{rng.uniform() * 12 - 6, rng.uniform() * 4 - 1, rng.uniform() * 12 - 6};
    Vec3 n = i % 5 == 0 ? Vec3{} : normalize(Vec3{rng.uniform() - 0.5f, rng.uniform(), rng.uniform() - 0.5f});
    pts.push_back({p, n});
  }
  pts.push_back({{0, 0, 0}, {0, 1, 0}});
  pts.push_back({{0, 3, 0}, {0, 1, 0}});   // above every light facing up: only the sun
  pts.push_back({{0, 3, 0}, {0, -1, 0}});  // facing down, with the sun behind
  return pts;
}

TEST(LightSampler, ProbabilitiesSumToOneAndSamplesReportThem) {
  std::vector<Light> v = many_lights(100);
  for (auto type : {LightSampling::Uniform, LightSampling::Power, LightSampling::Bvh}) {
    auto s = make_light_sampler(type, v, 12);
    for (auto [p, n] : probe_points()) {
      double sum = 0;
      for (int i = 0; i < int(v.size()); ++i) sum += s->pmf(p, n, i);
      // Uniform and power choose a light everywhere; the BVH may find both children of a
      // node without importance (its bounds were loose) and choose none: its
      // probabilities then sum to less than one, the rest being that failure (the
      // frequencies test below checks both).
      if (type == LightSampling::Bvh)
        EXPECT_LE(sum, 1.0 + 1e-5);
      else
        EXPECT_NEAR(sum, 1.0, 1e-5) << light_sampling_name(type);
      Pcg32 rng(10);
      for (int k = 0; k < 20; ++k) {
        auto pick = s->sample(p, n, rng.uniform());
        if (!pick) continue;
        EXPECT_EQ(pick->pmf, s->pmf(p, n, pick->light)) << light_sampling_name(type);
        EXPECT_TRUE(nee_light(v, size_t(pick->light)));
      }
    }
    // The environment is never chosen (other lights exist).
    EXPECT_EQ(s->pmf({0, 0, 0}, {0, 1, 0}, int(v.size()) - 1), 0.0f);
  }
}

TEST(LightSampler, ChoicesFollowTheProbabilities) {
  std::vector<Light> v = many_lights(100);
  Vec3 p{1.3f, 0, -0.7f}, n = normalize(Vec3{0.2f, 1, 0});
  for (auto type : {LightSampling::Uniform, LightSampling::Power, LightSampling::Bvh}) {
    auto s = make_light_sampler(type, v, 12);
    std::vector<double> observed(v.size() + 1, 0), expected(v.size() + 1, 0);
    const int count = 200000;
    Pcg32 rng(11 + uint64_t(type));
    for (int k = 0; k < count; ++k) {
      auto pick = s->sample(p, n, rng.uniform());
      observed[pick ? size_t(pick->light) : v.size()] += 1;
    }
    double sum = 0;
    for (size_t i = 0; i < v.size(); ++i) sum += expected[i] = count * double(s->pmf(p, n, int(i)));
    expected[v.size()] = std::max(count - sum, 0.0);  // failures: the mass missing
    auto r = test::chi2_test_frequencies(observed, expected, test::sidak_significance(0.01, 3), 5, int(v.size()));
    EXPECT_FALSE(r.reject) << light_sampling_name(type) << ": " << r.message;
  }
  // And the test sees a wrong claim: the BVH's choices are not uniform.
  auto s = make_light_sampler(LightSampling::Bvh, v, 12);
  std::vector<double> observed(v.size(), 0), expected(v.size(), 0);
  Pcg32 rng(14);
  for (int k = 0; k < 200000; ++k)
    if (auto pick = s->sample(p, n, rng.uniform())) observed[size_t(pick->light)] += 1;
  double total = 0;
  for (double o : observed) total += o;
  for (size_t i = 0; i + 1 < v.size(); ++i) expected[i] = total / double(v.size() - 1);
  EXPECT_TRUE(test::chi2_test_frequencies(observed, expected, 0.01).reject);
}

TEST(LightBvh, IsDeterministicAndShallow) {
  std::vector<Light> v = many_lights(100);
  std::vector<LightBounds> b;
  std::vector<int> ids;
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i].is_area()) {
      b.push_back(v[i].bounds());
      ids.push_back(int(i));
    }
  LightBvh t1(b, ids), t2(b, ids);
  EXPECT_EQ(t1.node_count(), 2 * ids.size() - 1);
  EXPECT_LE(t1.depth(), 16);  // 100 lights: log2 is 6.6
  Pcg32 rng(12);
  for (int k = 0; k < 100; ++k) {
    Vec3 p{rng.uniform() * 10 - 5, 0, rng.uniform() * 10 - 5};
    float u = rng.uniform();
    auto a = t1.sample(p, {0, 1, 0}, u), c = t2.sample(p, {0, 1, 0}, u);
    ASSERT_TRUE(a && c);
    EXPECT_EQ(a->light, c->light);
    EXPECT_EQ(a->pmf, c->pmf);
  }
}

TEST(LightBvh, PrefersTheLightsNearThePoint) {
  std::vector<Light> v = many_lights(100);
  v.erase(v.begin() + 100, v.end());  // area lights only
  auto bvh = make_light_sampler(LightSampling::Bvh, v, 12);
  auto power = make_light_sampler(LightSampling::Power, v, 12);
  // Right below a light the BVH chooses it several times more often than power does, and
  // many times more often than from the far corner of the grid.
  for (int k : {0, 1, 44, 55, 98}) {
    float x = float(k % 10) - 4.5f, z = float(k / 10) - 4.5f;
    EXPECT_GT(bvh->pmf({x, 0, z}, {0, 1, 0}, k), 3 * power->pmf({}, {}, k)) << k;
    Vec3 far{x > 0 ? -5.0f : 5.0f, 0, z > 0 ? -5.0f : 5.0f};  // the opposite corner of the grid
    EXPECT_GT(bvh->pmf({x, 0, z}, {0, 1, 0}, k), 10 * bvh->pmf(far, {0, 1, 0}, k)) << k;
  }
}

TEST(LightBvh, TreeImportanceEstimatesTheIrradianceUnderManyLights) {
  // With a sun, the tree and the sun are weighed by their irradiance estimates: under the
  // grid the tree's estimate is within a factor 2 of the sum of its lights' importances.
  std::vector<Light> v = many_lights(100);
  v.erase(v.begin() + 100, v.end());
  std::vector<LightBounds> b;
  std::vector<int> ids;
  for (size_t i = 0; i < v.size(); ++i) {
    b.push_back(v[i].bounds());
    ids.push_back(int(i));
  }
  LightBvh tree(b, ids);
  for (Vec3 p : {Vec3{0, 0, 0}, Vec3{-3, 0, 2}, Vec3{4.4f, 0.5f, -4.4f}}) {
    double sum = 0;
    for (const LightBounds& lb : b) sum += light_importance(lb, p, {0, 1, 0});
    double t = tree.tree_importance(p, {0, 1, 0});
    EXPECT_GT(t, 0.5 * sum);
    EXPECT_LT(t, 2 * sum);
  }
}

}  // namespace
}  // namespace dermis
