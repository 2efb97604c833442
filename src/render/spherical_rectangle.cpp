// Spherical-rectangle sampling (Ureña, Fajardo, King, EGSR 2013), in double precision.
#include "src/render/spherical_rectangle.h"

#include <algorithm>
#include <cmath>

namespace dermis {

namespace {

struct V {
  double x, y, z;
};
V vsub(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double vdot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V vcross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V vscale(V a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V to_d(Vec3 v) { return {v.x, v.y, v.z}; }

}  // namespace

SphericalRectangle::Edges SphericalRectangle::edges(Vec3 corner, Vec3 edge_u, Vec3 edge_v) {
  V ex = to_d(edge_u), ey = to_d(edge_v);
  double exl = std::sqrt(vdot(ex, ex)), eyl = std::sqrt(vdot(ey, ey));
  V x = vscale(ex, 1 / exl), y = vscale(ey, 1 / eyl);
  V z = vcross(x, y);
  return Edges{{x.x, x.y, x.z}, {y.x, y.y, y.z}, {z.x, z.y, z.z}, exl, eyl, corner};
}

SphericalRectangle::SphericalRectangle(Vec3 o, Vec3 corner, Vec3 edge_u, Vec3 edge_v)
    : SphericalRectangle(o, edges(corner, edge_u, edge_v)) {}

SphericalRectangle::SphericalRectangle(Vec3 o, const Edges& e) {
  V oo = to_d(o);
  V x{e.x[0], e.x[1], e.x[2]}, y{e.y[0], e.y[1], e.y[2]}, z{e.z[0], e.z[1], e.z[2]};
  V d = vsub(to_d(e.corner), oo);
  double z0 = vdot(d, z);
  // The local frame has the rectangle on its -z side.
  if (z0 > 0) {
    z = vscale(z, -1);
    z0 = -z0;
  }
  o_ = {oo.x, oo.y, oo.z};
  x_ = {x.x, x.y, x.z};
  y_ = {y.x, y.y, y.z};
  z_ = {z.x, z.y, z.z};
  x0_ = vdot(d, x);
  y0_ = vdot(d, y);
  x1_ = x0_ + e.ex_length;
  y1_ = y0_ + e.ey_length;
  z0_ = z0;
  S_ = 0;
  if (!(z0 < 0)) return;  // o in the plane: the rectangle is seen edge-on
  // The solid angle as two triangles by Van Oosterom and Strackee's formula ("The Solid
  // Angle of a Plane Triangle", IEEE TBME 1983): tan(W/2) = |a.(b x c)| /
  // (abc + (a.b)c + (a.c)b + (b.c)a); no acos and no cancellation for small angles, so
  // float keeps ~1e-6 relative accuracy (this is all pdf() needs, on every BSDF hit).
  Vec3 v00{float(x0_), float(y0_), float(z0)}, v01{float(x0_), float(y1_), float(z0)};
  Vec3 v10{float(x1_), float(y0_), float(z0)}, v11{float(x1_), float(y1_), float(z0)};
  float l00 = length(v00), l01 = length(v01), l10 = length(v10), l11 = length(v11);
  auto triangle = [](Vec3 a, float la, Vec3 b, float lb, Vec3 c, float lc) {
    float num = std::abs(dot(a, cross(b, c)));
    float den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2 * std::atan2(num, den);
  };
  S_ = double(triangle(v00, l00, v10, l10, v11, l11) + triangle(v00, l00, v11, l11, v01, l01));
}

Vec3 SphericalRectangle::sample(double u1, double u2) const {
  // The normals of the planes through o and the edges at x0 (n0: the y0 edge's, n2: the
  // y1 edge's, n3: the x0 edge's); the internal angles g2, g3 at the x0 edge give
  // k = 2 pi - g2 - g3 (Ureña et al., section 3), used here through its cosine and sine
  // only (no acos). The corners are (x0|x1, y0|y1, z0) in the local frame, so the normals
  // have closed forms: n0 = (0, z0, -y0) / l0, n2 = (0, -z0, y1) / l2, n3 = (z0, 0, -x0) / l3.
  double l0 = std::sqrt(z0_ * z0_ + y0_ * y0_), l2 = std::sqrt(z0_ * z0_ + y1_ * y1_);
  double l3 = std::sqrt(z0_ * z0_ + x0_ * x0_);
  // cos g2 = -n2.n3 = x0 y1 / (l2 l3), cos g3 = -n3.n0 = -x0 y0 / (l3 l0).
  double c2 = std::clamp(x0_ * y1_ / (l2 * l3), -1.0, 1.0), c3 = std::clamp(-x0_ * y0_ / (l3 * l0), -1.0, 1.0);
  double s2 = std::sqrt(1 - c2 * c2), s3 = std::sqrt(1 - c3 * c3);
  double cos_k = c2 * c3 - s2 * s3, sin_k = -(s2 * c3 + c2 * s3);
  double b0 = -y0_ / l0, b1 = y1_ / l2;  // n0.z, n2.z
  // First the x coordinate: the sub-rectangle [x0, xu] covers the fraction u1 of S, at the
  // angle au = u1 S + k.
  double cs = std::cos(u1 * S_), sn = std::sin(u1 * S_);
  double cos_au = cs * cos_k - sn * sin_k, sin_au = sn * cos_k + cs * sin_k;
  double fu = (cos_au * b0 - b1) / sin_au;
  double cu = std::copysign(1.0, fu) / std::sqrt(fu * fu + b0 * b0);
  if (std::isnan(cu)) cu = 0;  // sin(au) = 0 with a zero numerator: the middle
  cu = std::clamp(cu, -1.0, 1.0);
  double xu = -(cu * z0_) / std::sqrt(std::max(1 - cu * cu, 0.0));
  if (std::isnan(xu)) xu = x0_;
  xu = std::clamp(xu, x0_, x1_);
  // Then y along the segment at xu, uniform in the sine of its elevation.
  double dd = std::sqrt(xu * xu + z0_ * z0_);
  double h0 = y0_ / std::sqrt(dd * dd + y0_ * y0_);
  double h1 = y1_ / std::sqrt(dd * dd + y1_ * y1_);
  double hv = h0 + u2 * (h1 - h0);
  double hv2 = hv * hv;
  double yv = hv2 < 1 - 1e-12 ? hv * dd / std::sqrt(1 - hv2) : y1_;
  yv = std::clamp(yv, y0_, y1_);
  return {float(o_.x + xu * x_.x + yv * y_.x + z0_ * z_.x), float(o_.y + xu * x_.y + yv * y_.y + z0_ * z_.y),
          float(o_.z + xu * x_.z + yv * y_.z + z0_ * z_.z)};
}

}  // namespace dermis
