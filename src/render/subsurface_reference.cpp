// The area-sampling reference estimator of the subsurface integral (the estimator and its
// density: shading/bssrdf/reference.h), producing the same probe-hit list as the disk probes
// of King, Kulla, Conty and Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013.
#include "src/render/subsurface_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "src/core/frame.h"
#include "src/render/hit_point.h"
#include "src/render/render_scene.h"

namespace dermis {

namespace {

/// The polar strategy's frame on a triangle's plane: the foot f of xo's perpendicular, two
/// in-plane axes, and the radius R_d: the farthest corner from f, or Rmax if smaller, so
/// that the disk of radius R_d around f covers the part of the triangle inside the Rmax
/// sphere (the rest has no integrand).
struct TrianglePolar {
  Vec3 foot, e1, e2;
  float radius = 0;
};

TrianglePolar triangle_polar(const SetTriangle& t, Vec3 xo, float rmax) {
  TrianglePolar tp;
  Vec3 n = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
  float len = length(n);
  if (!(len > 0)) return tp;  // degenerate: never chosen (zero area)
  n = n / len;
  tp.foot = xo - n * dot(n, xo - t.p[0]);
  orthonormal_basis(n, tp.e1, tp.e2);
  for (const Vec3& p : t.p) tp.radius = std::max(tp.radius, length(p - tp.foot));
  tp.radius = std::min(tp.radius, rmax);
  return tp;
}

/// Density per unit area of the polar strategy at a point of the plane: the radius
/// rho = R_d s^2 (s uniform: density 1 / (2 sqrt(rho R_d))) and the angle uniform,
///   1 / (4 pi sqrt(R_d) rho^(3/2));
/// 0 beyond R_d. Why a second strategy: Burley's profile goes as 1 / r at xo, and uniform
/// area sampling of a 1 / r peak has a (logarithmically) infinite variance; the mixture's
/// density is at least half this one, which bounds R / p near xo, and the squared warp
/// keeps the samples near xo where the profile lives when the triangle is much larger.
float polar_density(const TrianglePolar& tp, Vec3 x) {
  float rho = length(x - tp.foot);
  if (!(tp.radius > 0) || !(rho < tp.radius)) return 0;
  // why: a point that rounds onto the foot has an infinite density (its weight is 0, not
  // the profile's clamped peak over a finite density).
  if (!(rho > 0)) return std::numeric_limits<float>::infinity();
  return 1 / (4 * kPi * std::sqrt(tp.radius) * rho * std::sqrt(rho));
}

/// A uniform point on the triangle: barycentrics (u, v) of p1, p2 from (sqrt s1 (1 - s2),
/// sqrt s1 s2).
std::optional<Vec2> uniform_on_triangle(Vec2 s) {
  float root = std::sqrt(s.x);
  return Vec2{root * (1 - s.y), root * s.y};
}

/// A point by the polar strategy, as barycentrics (u, v) of p1, p2; nothing when it falls
/// outside the triangle.
std::optional<Vec2> polar_on_triangle(const SetTriangle& t, const TrianglePolar& tp, Vec2 s) {
  if (!(tp.radius > 0)) return std::nullopt;
  float rho = s.x * s.x * tp.radius, phi = 2 * kPi * s.y;
  Vec3 x = tp.foot + (tp.e1 * std::cos(phi) + tp.e2 * std::sin(phi)) * rho;
  Vec3 a = t.p[1] - t.p[0], b = t.p[2] - t.p[0], d = x - t.p[0];
  float aa = dot(a, a), ab = dot(a, b), bb = dot(b, b), da = dot(d, a), db = dot(d, b);
  float den = aa * bb - ab * ab;
  if (!(den > 0)) return std::nullopt;
  float bu = (bb * da - ab * db) / den, bv = (aa * db - ab * da) / den;
  if (!(bu >= 0 && bv >= 0 && bu + bv <= 1)) return std::nullopt;
  return Vec2{bu, bv};
}

}  // namespace

void sample_reference_hits(const ProbeContext& c, BounceSampler& bs, std::vector<ProbeHit>& hits) {
  hits.clear();
  const SubsurfaceParams& params = c.m.subsurface;
  const float rmax = c.profile.rmax();
  if (!(rmax > 0)) return;
  static thread_local std::vector<SetTriangle> tris;
  static thread_local std::vector<double> cdf;
  static thread_local std::vector<double> weight;
  c.s.accel.set_triangles_near(params.set, c.xo.p, rmax, c.xo.time, tris);

  // Cumulative a_i g_i over the candidate triangles, in double: there may be thousands.
  cdf.resize(tris.size());
  weight.resize(tris.size());
  double total = 0;
  const ReferenceTriangleWeight g(c.profile);
  for (size_t i = 0; i < tris.size(); ++i) {
    const SetTriangle& t = tris[i];
    double area = 0.5 * double(length(cross(t.p[1] - t.p[0], t.p[2] - t.p[0])));
    weight[i] = params.test.reference_area_only ? 1.0 : double(g(t.distance));
    total += area * weight[i];
    cdf[i] = total;
  }
  if (!(total > 0) || !std::isfinite(total)) return;

  const int n = std::max(params.reference_samples, 1);
  // Triangles this close to xo (a hundredth of Rmax, about a fifth of a Burley length)
  // also get the polar strategy.
  const float near = rmax * 0.01f;
  const Ray at_time{c.xo.p, {0, 0, 1}, 0, 0, c.xo.time};  // make_probe_point reads its time only
  for (int k = 0; k < n; ++k) {
    // Pair 1: x the triangle, y the strategy on it; pair 2: the point (extras n .. 2n - 1,
    // after the first pairs' extras 1 .. n - 1).
    Vec2 u = k == 0 ? bs.get(BounceDim::probe) : bs.extra(BounceDim::probe, uint32_t(k));
    // The first pair's x below c.u1_lo chose the coat's branch; the rest is rescaled.
    if (k == 0) u.x = first_probe_x(c, u.x);
    Vec2 v = bs.extra(BounceDim::probe, uint32_t(n + k));
    // Triangle j with probability a_j g_j / total.
    double x = double(u.x) * total;
    size_t j = size_t(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
    j = std::min(j, tris.size() - 1);
    double area = cdf[j] - (j == 0 ? 0.0 : cdf[j - 1]);
    if (!(area > 0)) continue;
    area /= weight[j];
    const TrianglePolar tp = triangle_polar(tris[j], c.xo.p, rmax);
    // why: only the triangles that touch xo hold the profile's 1 / r peak; elsewhere R is
    // bounded and area sampling alone is better.
    const float alpha = tris[j].distance <= near ? 0.5f : 0.0f;
    std::optional<Vec2> b = u.y >= alpha ? uniform_on_triangle(v) : polar_on_triangle(tris[j], tp, v);
    if (!b) continue;  // a polar point outside the triangle: the integrand's estimate is 0
    Hit h;
    h.u = b->x;
    h.v = b->y;
    h.mesh = tris[j].object;
    h.prim = tris[j].prim;
    // The exit faces out on the side the path entered from, as for probe hits.
    ShadingPoint sp = make_probe_point(c.s, h, at_time, c.xo.side, c.cone_width);
    float r = length(sp.p - c.xo.p);
    if (!(r <= rmax)) continue;  // outside the sphere the probes cover: the integrand is 0
    const Material& mi = c.s.material(sp.object);
    // why: probe scenes hold only subsurface objects of the set; anything else is a bug.
    if (!mi.is_subsurface()) continue;
    // p(xi) = a_j g_j / total x q_j(xi), q_j = (1 - alpha) / a_j + alpha x polar density.
    const Vec3 xi = tris[j].p[0] * (1 - b->x - b->y) + tris[j].p[1] * b->x + tris[j].p[2] * b->y;
    double q = (1 - alpha) / area + (alpha > 0 ? alpha * double(polar_density(tp, xi)) : 0.0);
    double inv_pdf = total / (double(n) * area * weight[j] * q);
    add_entry(c, sp, mi, r, float(inv_pdf), uint32_t(hits.size()), hits);  // stream: its place in the list
  }
}

float radial_disk_factor(Vec3 xo, Vec3 xi, const ProbeSegment& seg) {
  if (!(seg.radius > 0)) return 0;
  float f = length(xi - xo) / seg.radius;
  return std::isfinite(f) ? f : 0.0f;
}

}  // namespace dermis
