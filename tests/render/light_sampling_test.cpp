// Sampling of single lights: quads by solid angle (spherical rectangles, Ureña et al. 2013)
// or by area (parallelograms, tiny solid angles), spheres by their cone. Each sampler has
// the three tests of DESIGN §4: its density against a closed form, the density
// integrating to one, and a chi-square test of its samples against the density; and the
// irradiance it estimates against Lambert's closed form for polygons.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "src/core/sampler.h"
#include "src/render/lights.h"
#include "src/render/spherical_rectangle.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

constexpr double kPiD = std::numbers::pi;
// Chi-square tests in this file, for the Šidák correction of the family-wise level.
constexpr int kChi2Tests = 7;

test::Chi2Options light_chi2_options(uint64_t seed) {
  test::Chi2Options o;
  o.sample_count = 400000;
  o.seed = seed;
  o.test_count = kChi2Tests;
  return o;
}

/// Chi-square test of a light's sampled directions from p (for a lobe of normal n, or
/// none) against its own pdf (evaluated where the direction meets the light).
test::Chi2Result chi2_light_directions(const Light& light, Vec3 p, uint64_t seed, Vec3 n = {}) {
  return test::chi2_test_directions(
      [&](Pcg32& rng) -> std::optional<Vec3> {
        auto s = light.sample(p, {rng.uniform(), rng.uniform()}, n);
        if (!s) return std::nullopt;
        return s->wi;
      },
      [&](Vec3 w) {
        Rgb Le;
        auto t = light.intersect(Ray{p, w}, Le);
        return t ? double(light.pdf(p, w, *t, n)) : 0.0;
      },
      light_chi2_options(seed));
}

LightDesc quad_desc(Vec3 corner, Vec3 eu, Vec3 ev, bool two_sided = false) {
  LightDesc d;
  d.type = LightType::Quad;
  d.corner = corner;
  d.edge_u = eu;
  d.edge_v = ev;
  d.two_sided = two_sided;
  d.intensity = 2;
  return d;
}

LightDesc sphere_desc(Vec3 c, float r) {
  LightDesc d;
  d.type = LightType::Sphere;
  d.center = c;
  d.radius = r;
  d.intensity = 3;
  return d;
}

/// Solid angle of the rectangle [0, a] x [0, b] at height d above its corner (0, 0).
double corner_solid_angle(double a, double b, double d) {
  return std::atan(a * b / (d * std::sqrt(a * a + b * b + d * d)));
}

/// Irradiance at p (normal n) from a uniformly emitting polygon of radiance L, by Lambert's
/// formula: E = L/2 * sum over edges of the angle they subtend times n . (unit normal of
/// the plane through p and the edge).
double polygon_irradiance(Vec3 p, Vec3 n, const std::vector<Vec3>& poly, double L) {
  // In double: the corners of a small distant light are 1e-3 rad apart, where a float
  // acos of their dot product keeps only a few digits.
  using D3 = std::array<double, 3>;
  auto unit = [&](Vec3 q) {
    D3 v{double(q.x) - p.x, double(q.y) - p.y, double(q.z) - p.z};
    double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return D3{v[0] / l, v[1] / l, v[2] / l};
  };
  double sum = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    D3 a = unit(poly[i]), b = unit(poly[(i + 1) % poly.size()]);
    D3 g{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double gl = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double angle = std::atan2(gl, c);  // accurate for small angles
    sum += angle * (n.x * g[0] + n.y * g[1] + n.z * g[2]) / gl;
  }
  return L / 2 * std::abs(sum);
}

std::vector<Vec3> quad_polygon(const LightDesc& d) {
  return {d.corner, d.corner + d.edge_u, d.corner + d.edge_u + d.edge_v, d.corner + d.edge_v};
}

/// Coordinates (a, b) of a point q in the quad's edge frame.
Vec2 quad_coords(const LightDesc& d, Vec3 q) {
  Vec3 r = q - d.corner;
  float uu = dot(d.edge_u, d.edge_u), uv = dot(d.edge_u, d.edge_v), vv = dot(d.edge_v, d.edge_v);
  float ru = dot(r, d.edge_u), rv = dot(r, d.edge_v), det = uu * vv - uv * uv;
  return {(ru * vv - rv * uv) / det, (rv * uu - ru * uv) / det};
}

/// Density of the light's samples per unit of the quad's (a, b) parameters, from its
/// solid-angle pdf: pdf_sa * cos_l * area / d^2.
double quad_param_pdf(const Light& light, const LightDesc& d, Vec3 p, double a, double b) {
  Vec3 q = d.corner + d.edge_u * float(a) + d.edge_v * float(b);
  Vec3 w = q - p;
  float t = length(w);
  w = w / t;
  Vec3 nn = cross(d.edge_u, d.edge_v);
  double area = length(nn);
  double cos_l = std::abs(dot(w, nn / float(area)));
  return double(light.pdf(p, w, t)) * cos_l * area / (double(t) * t);
}

// ---- the spherical rectangle itself ---------------------------------------------------

TEST(SphericalRectangle, SolidAngleMatchesClosedForms) {
  // Centred above a 2a x 2b rectangle: four corner rectangles.
  for (double h : {0.001, 0.1, 0.7, 3.0, 40.0}) {  // 0.001: nearly 2 pi, each triangle near pi
    SphericalRectangle sr({0, float(h), 0}, {-1, 0, -0.5f}, {2, 0, 0}, {0, 0, 1});
    double expect = 4 * corner_solid_angle(1, 0.5, h);
    EXPECT_NEAR(sr.solid_angle(), expect, 1e-6 * expect) << "h " << h;
  }
  // Off centre, outside the footprint: a difference of corner rectangles.
  SphericalRectangle sr({-0.5f, 0.8f, 0.2f}, {0, 0, 0}, {1.5f, 0, 0}, {0, 0, 1});
  double expect = (corner_solid_angle(2.0, 0.8, 0.8) - corner_solid_angle(0.5, 0.8, 0.8)) +
                  (corner_solid_angle(2.0, 0.2, 0.8) - corner_solid_angle(0.5, 0.2, 0.8));
  EXPECT_NEAR(sr.solid_angle(), expect, 1e-6 * expect);
  // From either side, and zero in its plane.
  SphericalRectangle below({0, -0.7f, 0}, {-1, 0, -0.5f}, {2, 0, 0}, {0, 0, 1});
  EXPECT_NEAR(below.solid_angle(), 4 * corner_solid_angle(1, 0.5, 0.7), 1e-6);
  EXPECT_EQ(SphericalRectangle({3, 0, 0}, {-1, 0, -0.5f}, {2, 0, 0}, {0, 0, 1}).solid_angle(), 0.0);
}

TEST(SphericalRectangle, SamplesLieOnTheRectangle) {
  Vec3 o{0.3f, 0.9f, -0.2f};
  SphericalRectangle sr(o, {-1, 0, -0.5f}, {2, 0, 0}, {0, 0, 1});
  Pcg32 rng(3);
  for (int i = 0; i < 2000; ++i) {
    Vec3 q = sr.sample(rng.uniform_double(), rng.uniform_double());
    EXPECT_NEAR(q.y, 0, 1e-6);
    EXPECT_GE(q.x, -1 - 1e-5f);
    EXPECT_LE(q.x, 1 + 1e-5f);
    EXPECT_GE(q.z, -0.5f - 1e-5f);
    EXPECT_LE(q.z, 0.5f + 1e-5f);
  }
  // u = 0 and u = 1 reach opposite edges.
  EXPECT_NEAR(sr.sample(0, 0.5).x, -1, 1e-5);
  EXPECT_NEAR(sr.sample(1, 0.5).x, 1, 1e-5);
  EXPECT_NEAR(sr.sample(0.5, 0).z, -0.5, 1e-5);
  EXPECT_NEAR(sr.sample(0.5, 1).z, 0.5, 1e-5);
}

// ---- quad lights -----------------------------------------------------------------------

TEST(QuadLight, RectangleDensityIsOneOverItsSolidAngle) {
  LightDesc d = quad_desc({-1, 2, -0.5f}, {2, 0, 0}, {0, 0, 1});  // faces -y
  Light light(d, nullptr);
  ASSERT_TRUE(light.is_rectangle());
  Vec3 p{0, 0, 0};
  double expect = 1 / (4 * corner_solid_angle(1, 0.5, 2));
  Pcg32 rng(4);
  for (int i = 0; i < 100; ++i) {
    auto s = light.sample(p, {rng.uniform(), rng.uniform()});
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->pdf, expect, 1e-5 * expect);
    EXPECT_NEAR(light.pdf(p, s->wi, s->dist), s->pdf, 1e-6f * s->pdf);
    Rgb Le;
    auto t = light.intersect(Ray{p, s->wi}, Le);
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, s->dist, 1e-4f * s->dist);
  }
  // Behind a one-sided quad: nothing; a two-sided one lights both sides.
  EXPECT_FALSE(light.sample({0, 3, 0}, {0.5f, 0.5f}));
  EXPECT_EQ(light.pdf({0, 3, 0}, {0, -1, 0}, 1), 0.0f);
  Light two(quad_desc({-1, 2, -0.5f}, {2, 0, 0}, {0, 0, 1}, true), nullptr);
  auto s = two.sample({0, 3, 0}, {0.5f, 0.5f});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->pdf, 1 / (4 * corner_solid_angle(1, 0.5, 1)), 1e-4);
}

TEST(QuadLight, ParallelogramAndTinyRectangleUseAreaDensity) {
  // A parallelogram (edges at 60 degrees) is area-sampled: pdf = d^2 / (cos * area).
  LightDesc d = quad_desc({-1, 2, -0.5f}, {2, 0, 0}, {1, 0, 1.7f});
  Light para(d, nullptr);
  EXPECT_FALSE(para.is_rectangle());
  Pcg32 rng(5);
  float area = length(cross(d.edge_u, d.edge_v));
  for (int i = 0; i < 100; ++i) {
    auto s = para.sample({0.2f, 0, 0.1f}, {rng.uniform(), rng.uniform()});
    ASSERT_TRUE(s);
    float cos_l = std::abs(s->wi.y);
    EXPECT_NEAR(s->pdf, s->dist * s->dist / (cos_l * area), 1e-5f * s->pdf);
  }
  // A rectangle below kMinSolidAngle falls back to area sampling: far away the two
  // densities agree to the light's relative extent.
  LightDesc far = quad_desc({-0.01f, 20, -0.01f}, {0.02f, 0, 0}, {0, 0, 0.02f});
  Light tiny(far, nullptr);
  ASSERT_LT(SphericalRectangle({0, 0, 0}, far.corner, far.edge_u, far.edge_v).solid_angle(),
            SphericalRectangle::kMinSolidAngle);
  auto s = tiny.sample({0, 0, 0}, {0.3f, 0.6f});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->pdf, s->dist * s->dist / (std::abs(s->wi.y) * 0.0004f), 1e-4f * s->pdf);
  EXPECT_NEAR(s->pdf, 400.0f / 0.0004f, 1e-3f * s->pdf);
}

TEST(QuadLight, DensityIntegratesToOne) {
  struct Case {
    LightDesc d;
    Vec3 p;
  };
  std::vector<Case> cases = {
      {quad_desc({-1, 2, -0.5f}, {2, 0, 0}, {0, 0, 1}), {0.3f, 0, 0.2f}},           // rectangle, solid angle
      {quad_desc({-1, 2, -0.5f}, {2, 0, 0}, {1, 0, 1.7f}), {0.3f, 0, 0.2f}},        // parallelogram, area
      {quad_desc({0.5f, 0.05f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {0, 0, 0}},           // grazing, beside it
      {quad_desc({-0.01f, 20, -0.01f}, {0.02f, 0, 0}, {0, 0, 0.02f}), {0, 0, 0}}};  // tiny: area
  for (size_t c = 0; c < cases.size(); ++c) {
    Light light(cases[c].d, nullptr);
    // Over the quad's parameters (a smooth integrand): the density of its points.
    double integral =
        test::integrate_2d([&](double a, double b) { return quad_param_pdf(light, cases[c].d, cases[c].p, a, b); }, 0,
                           1, 0, 1, 1e-9, 1e-6);
    EXPECT_NEAR(integral, 1.0, 2e-4) << "case " << c;
  }
  // Over the sphere of directions, for the rectangle.
  Light light(cases[0].d, nullptr);
  double sphere = test::integrate_sphere([&](Vec3 w) {
    Rgb Le;
    auto t = light.intersect(Ray{cases[0].p, w}, Le);
    return t ? double(light.pdf(cases[0].p, w, *t)) : 0.0;
  });
  EXPECT_NEAR(sphere, 1.0, 2e-3);
}

void expect_quad_samples_follow_pdf(const LightDesc& d, Vec3 p, uint64_t seed) {
  Light light(d, nullptr);
  auto r = test::chi2_test_2d(
      [&](Pcg32& rng) -> std::optional<Vec2> {
        auto s = light.sample(p, {rng.uniform(), rng.uniform()});
        if (!s) return std::nullopt;
        return quad_coords(d, p + s->wi * s->dist);
      },
      [&](double a, double b) { return quad_param_pdf(light, d, p, a, b); }, {0, 1, 0, 1}, light_chi2_options(seed));
  EXPECT_FALSE(r.reject) << r.message;
}

TEST(QuadLightChi2, RectangleSamplesFollowThePdf) {
  // Close to the light and off its centre, where solid angle and area densities differ most.
  expect_quad_samples_follow_pdf(quad_desc({-1, 0.4f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {0.6f, 0, 0.3f}, 11);
}

TEST(QuadLightChi2, ParallelogramSamplesFollowThePdf) {
  expect_quad_samples_follow_pdf(quad_desc({-1, 0.4f, -0.5f}, {2, 0, 0}, {1, 0, 1.7f}), {0.6f, 0, 0.3f}, 12);
}

TEST(QuadLightChi2, TwoSidedRectangleFromBehindFollowsThePdf) {
  expect_quad_samples_follow_pdf(quad_desc({-1, 0.4f, -0.5f}, {2, 0, 0}, {0, 0, 1}, true), {-0.4f, 1.1f, 0.1f}, 13);
}

TEST(QuadLightChi2, RectangleDirectionsFollowThePdf) {
  LightDesc d = quad_desc({-1, 0.8f, -0.5f}, {2, 0, 0}, {0, 0, 1.5f});
  Light light(d, nullptr);
  Vec3 p{0.3f, 0, 0.2f};
  auto r = chi2_light_directions(light, p, 14);
  EXPECT_FALSE(r.reject) << r.message;
}

TEST(SphericalRectangle, InvertUndoesSample) {
  SphericalRectangle sr({0.3f, 0, 0.2f}, {-1, 0.8f, -0.5f}, {2, 0, 0}, {0, 0, 1.5f});
  Pcg32 rng(31);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const double u1 = rng.uniform(), u2 = rng.uniform();
    const Vec3 d = normalize(sr.sample(u1, u2) - Vec3{0.3f, 0, 0.2f});
    double v1 = -1, v2 = -1;
    ASSERT_TRUE(sr.invert(d, v1, v2));
    worst = std::max({worst, std::abs(v1 - u1), std::abs(v2 - u2)});
  }
  // The float direction carries about 1e-7 of rounding.
  EXPECT_LT(worst, 2e-5);
  double v1, v2;
  EXPECT_FALSE(sr.invert({0, -1, 0}, v1, v2));  // away from the plane
}

TEST(QuadLight, CosineWarpedDensityIsConsistentAndIntegratesToOne) {
  // With a lobe's normal the rectangle's samples follow the cosines at its corners: the
  // density pdf() reports is the samples' own, it integrates to one over the light, and it
  // is larger towards the normal than away from it.
  LightDesc d = quad_desc({-1, 0.8f, -0.5f}, {2, 0, 0}, {0, 0, 1.5f});  // faces -y
  Light light(d, nullptr);
  const Vec3 p{0.3f, 0, 0.2f};
  for (Vec3 n : {Vec3{0, 1, 0}, normalize(Vec3{1, 1, 0.3f}), normalize(Vec3{-1, 0.2f, 0})}) {
    Pcg32 rng(32);
    for (int i = 0; i < 200; ++i) {
      auto s = light.sample(p, {rng.uniform(), rng.uniform()}, n);
      ASSERT_TRUE(s);
      EXPECT_NEAR(light.pdf(p, s->wi, s->dist, n), s->pdf, 1e-4f * s->pdf);
    }
    double sphere = test::integrate_sphere([&](Vec3 w) {
      Rgb Le;
      auto t = light.intersect(Ray{p, w}, Le);
      return t ? double(light.pdf(p, w, *t, n)) : 0.0;
    });
    EXPECT_NEAR(sphere, 1.0, 2e-3) << n.x << " " << n.y << " " << n.z;
  }
  // Tilted to +x: the corner at x = 1 is denser than the one at x = -1.
  const Vec3 n = normalize(Vec3{1, 1, 0});
  auto towards = [&](Vec3 q) {
    Vec3 w = q - p;
    float t = length(w);
    return light.pdf(p, w / t, t, n);
  };
  EXPECT_GT(towards({0.95f, 0.8f, 0.4f}), 2 * towards({-0.95f, 0.8f, 0.4f}));
}

TEST(QuadLightChi2, CosineWarpedDirectionsFollowThePdf) {
  LightDesc d = quad_desc({-1, 0.8f, -0.5f}, {2, 0, 0}, {0, 0, 1.5f});
  Light light(d, nullptr);
  auto r = chi2_light_directions(light, {0.3f, 0, 0.2f}, 16, normalize(Vec3{1, 1, 0.3f}));
  EXPECT_FALSE(r.reject) << r.message;
  // Close beside a large light, the normal nearly along it: the warp at its strongest.
  LightDesc big = quad_desc({-2, 0.3f, -2}, {4, 0, 0}, {0, 0, 4});
  Light wide(big, nullptr);
  auto r2 = chi2_light_directions(wide, {1.5f, 0, 0}, 17, normalize(Vec3{-1, 0.15f, 0}));
  EXPECT_FALSE(r2.reject) << r2.message;
}

TEST(QuadLightChi2, WrongDensityIsRejected) {
  // The harness sees the difference between area and solid-angle sampling close to the
  // light: claiming the area density for solid-angle samples must fail.
  LightDesc d = quad_desc({-1, 0.4f, -0.5f}, {2, 0, 0}, {0, 0, 1});
  Light light(d, nullptr);
  Vec3 p{0.6f, 0, 0.3f};
  auto r = test::chi2_test_2d(
      [&](Pcg32& rng) -> std::optional<Vec2> {
        auto s = light.sample(p, {rng.uniform(), rng.uniform()});
        if (!s) return std::nullopt;
        return quad_coords(d, p + s->wi * s->dist);
      },
      [](double, double) { return 1.0; }, {0, 1, 0, 1}, light_chi2_options(15));
  EXPECT_TRUE(r.reject) << r.message;
}

/// Mean and standard error of the light-sampling estimate of irradiance at p (normal n),
/// the samples warped by the cosine to n when `warp`.
test::MeanVar irradiance_estimate(const Light& light, Vec3 p, Vec3 n, int count, uint64_t seed, bool warp = false) {
  Pcg32 rng(seed);
  test::MeanVar mv;
  for (int i = 0; i < count; ++i) {
    auto s = light.sample(p, {rng.uniform(), rng.uniform()}, warp ? n : Vec3{});
    double v = 0;
    if (s && s->pdf > 0) v = double(s->Li.g) * std::max(0.0f, dot(s->wi, n)) / s->pdf;
    mv.add(v);
  }
  return mv;
}

TEST(QuadLight, IrradianceEstimateMatchesLambertsFormula) {
  struct Case {
    LightDesc d;
    Vec3 p, n;
  };
  std::vector<Case> cases = {
      {quad_desc({-1, 0.5f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {0.7f, 0, 0.1f}, {0, 1, 0}},          // close, solid angle
      {quad_desc({-1, 0.5f, -0.5f}, {2, 0, 0}, {0.8f, 0, 1}), {0.7f, 0, 0.1f}, {0, 1, 0}},       // parallelogram
      {quad_desc({-0.01f, 20, -0.01f}, {0.02f, 0, 0}, {0, 0, 0.02f}), {0.5f, 0, 0}, {0, 1, 0}},  // tiny: area
      {quad_desc({-1, 0.5f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {1.5f, 0.3f, 0}, normalize(Vec3{-1, 1, 0})}};  // tilted
  for (size_t c = 0; c < cases.size(); ++c) {
    Light light(cases[c].d, nullptr);
    auto mv = irradiance_estimate(light, cases[c].p, cases[c].n, 200000, 20 + c);
    double expect = polygon_irradiance(cases[c].p, cases[c].n, quad_polygon(cases[c].d), light.radiance().g);
    EXPECT_NEAR(mv.mean, expect, 4 * mv.std_error() + 1e-6 * expect) << "case " << c;
    // Solid-angle sampling of a rectangle leaves only the cosine at the receiver to vary.
    if (c == 0) {
      EXPECT_LT(mv.std_error() / mv.mean, 0.002);
    }
  }
}

TEST(QuadLight, CosineWarpKeepsTheIrradianceAndLowersItsVariance) {
  // Lambert's formula again, now with the samples warped by the receiver's cosine (every
  // light wholly above the receiver's horizon, where Lambert's formula is the integral of
  // the clamped cosine): the same mean within its standard error in every case, and a
  // smaller variance where the cosine falls from one side of the light to the other, which
  // its corners show. Where it peaks inside the light and falls to every corner (the last
  // case: the receiver just below the light's edge, facing it) the bilinear warp cannot
  // follow it and the variance rises (by about 1.6 x there); that case checks the mean only.
  struct Case {
    LightDesc d;
    Vec3 p, n;
    bool lower;  // the warp must lower the variance
  };
  std::vector<Case> cases = {
      {quad_desc({-1, 0.5f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {0.7f, 0, 0.1f}, {0, 1, 0}, true},
      {quad_desc({-2, 0.5f, -2}, {4, 0, 0}, {0, 0, 4}), {1.5f, 0, 0.3f}, {0, 1, 0}, true},
      {quad_desc({-2, 0.5f, -2}, {4, 0, 0}, {0, 0, 4}), {-1.2f, 0, -0.5f}, normalize(Vec3{0.4f, 1, 0.2f}), true},
      {quad_desc({-1, 0.5f, -0.5f}, {2, 0, 0}, {0, 0, 1}), {1.5f, 0.3f, 0}, normalize(Vec3{-1, 1, 0}), false}};
  for (size_t c = 0; c < cases.size(); ++c) {
    Light light(cases[c].d, nullptr);
    const double expect = polygon_irradiance(cases[c].p, cases[c].n, quad_polygon(cases[c].d), light.radiance().g);
    auto plain = irradiance_estimate(light, cases[c].p, cases[c].n, 100000, 40 + c);
    auto warped = irradiance_estimate(light, cases[c].p, cases[c].n, 100000, 50 + c, true);
    EXPECT_NEAR(warped.mean, expect, 4 * warped.std_error() + 1e-6 * expect) << "case " << c;
    // Each variance is estimated from 1e5 samples, to about 1 % (the relative error of a
    // sample variance is about sqrt(2 / n) for these bounded integrands): a ratio below 0.9
    // is the warp's gain, not the estimates' error. (Measured: 0.57, 0.73, 0.80; the last
    // case 1.64.)
    if (cases[c].lower) {
      EXPECT_LT(warped.variance(), 0.9 * plain.variance()) << "case " << c;
    }
  }
}

// ---- sphere lights ---------------------------------------------------------------------

/// Distance along unit w from p to the near side of the sphere, in double precision (the
/// float intersection of Light::intersect loses small distant spheres), or -1 on a miss.
double sphere_near_root(Vec3 p, Vec3 w, Vec3 c, float r) {
  double cp[3] = {double(c.x) - p.x, double(c.y) - p.y, double(c.z) - p.z};
  double wd[3] = {w.x, w.y, w.z};
  double wl = std::sqrt(wd[0] * wd[0] + wd[1] * wd[1] + wd[2] * wd[2]);
  double b = (cp[0] * wd[0] + cp[1] * wd[1] + cp[2] * wd[2]) / wl;
  double perp2 = cp[0] * cp[0] + cp[1] * cp[1] + cp[2] * cp[2] - b * b;
  // why: the float direction carries ~1e-7 rad of rounding, which moves the line by that
  // much times the distance.
  double slack = 2e-7 * std::sqrt(cp[0] * cp[0] + cp[1] * cp[1] + cp[2] * cp[2]);
  double rr = double(r) + slack;
  if (perp2 > rr * rr) return -1;
  return b - std::sqrt(std::max(double(r) * r - perp2, 0.0));
}

double sphere_pdf_closed_form(Vec3 p, const LightDesc& d) {
  double d2 = double(length_squared(d.center - p)), r2 = double(d.radius) * d.radius;
  return 1 / (2 * kPiD * (1 - std::sqrt(1 - r2 / d2)));
}

TEST(SphereLight, DensityIsUniformOverItsCone) {
  for (auto [c, r] : {std::pair{Vec3{0, 3, 0}, 1.0f}, std::pair{Vec3{1, 1.2f, 0.5f}, 1.1f},
                      std::pair{Vec3{0, 100, 0}, 0.01f}, std::pair{Vec3{0, 1000, 0}, 0.001f}}) {
    LightDesc d = sphere_desc(c, r);
    Light light(d, nullptr);
    Vec3 p{0, 0, 0};
    double expect = sphere_pdf_closed_form(p, d);
    Pcg32 rng(6);
    for (int i = 0; i < 200; ++i) {
      auto s = light.sample(p, {rng.uniform(), rng.uniform()});
      ASSERT_TRUE(s);
      ASSERT_TRUE(std::isfinite(s->pdf)) << "radius " << r;
      EXPECT_NEAR(s->pdf, expect, 1e-4 * expect) << "radius " << r;
      EXPECT_EQ(light.pdf(p, s->wi, s->dist), s->pdf);
      // The sampled direction reaches the sphere, and the distance is that of its near side.
      double t = sphere_near_root(p, s->wi, c, r);
      ASSERT_GT(t, 0) << "radius " << r;
      EXPECT_NEAR(s->dist, t, 0.05 * r + 1e-6 * t) << "radius " << r;
    }
  }
  // From inside: no light.
  Light light(sphere_desc({0, 0, 0}, 1), nullptr);
  EXPECT_FALSE(light.sample({0.2f, 0, 0}, {0.5f, 0.5f}));
}

TEST(SphereLight, DensityIntegratesToOne) {
  LightDesc d = sphere_desc({0.3f, 2, -0.4f}, 0.9f);
  Light light(d, nullptr);
  Vec3 p{0, 0, 0};
  double integral = test::integrate_sphere([&](Vec3 w) {
    Rgb Le;
    auto t = light.intersect(Ray{p, w}, Le);
    return t ? double(light.pdf(p, w, *t)) : 0.0;
  });
  EXPECT_NEAR(integral, 1.0, 2e-3);
}

TEST(SphereLightChi2, DirectionsFollowThePdf) {
  LightDesc d = sphere_desc({0.3f, 1.5f, -0.4f}, 0.9f);
  Light light(d, nullptr);
  Vec3 p{0, 0, 0};
  auto r = chi2_light_directions(light, p, 16);
  EXPECT_FALSE(r.reject) << r.message;
}

TEST(SphereLight, IrradianceEstimateMatchesClosedForm) {
  // Wholly above the horizon: E = pi L sin^2(alpha) cos(theta).
  for (auto [c, r] : {std::pair{Vec3{0.5f, 2, 0}, 0.8f}, std::pair{Vec3{0, 100, 3}, 0.01f}}) {
    LightDesc d = sphere_desc(c, r);
    Light light(d, nullptr);
    Vec3 p{0, 0, 0}, n{0, 1, 0};
    auto mv = irradiance_estimate(light, p, n, 100000, 30);
    double d2 = double(length_squared(c));
    double expect = kPiD * light.radiance().g * (double(r) * r / d2) * (c.y / std::sqrt(d2));
    EXPECT_NEAR(mv.mean, expect, 4 * mv.std_error() + 1e-5 * expect) << "radius " << r;
  }
}

}  // namespace
}  // namespace dermis
