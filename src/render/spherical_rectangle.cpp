// Spherical-rectangle sampling (Ureña, Fajardo, King, EGSR 2013), in double precision.
#include "src/render/spherical_rectangle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dermis {

namespace {

struct V {
  double x, y, z;
};
V vsub(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double vdot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V vcross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V vscale(V a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V vnormalize(V a) {
  double l = std::sqrt(vdot(a, a));
  return l > 0 ? vscale(a, 1 / l) : V{0, 0, 0};
}
V to_d(Vec3 v) { return {v.x, v.y, v.z}; }
// Internal angle between two great-circle edges from their (inward) plane normals.
double angle_between(V a, V b) { return std::acos(std::clamp(-vdot(a, b), -1.0, 1.0)); }

}  // namespace

SphericalRectangle::SphericalRectangle(Vec3 o, Vec3 corner, Vec3 edge_u, Vec3 edge_v) {
  V ex = to_d(edge_u), ey = to_d(edge_v);
  double exl = std::sqrt(vdot(ex, ex)), eyl = std::sqrt(vdot(ey, ey));
  V oo = to_d(o);
  V x = vscale(ex, 1 / exl), y = vscale(ey, 1 / eyl);
  V z = vcross(x, y);
  V d = vsub(to_d(corner), oo);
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
  x1_ = x0_ + exl;
  y1_ = y0_ + eyl;
  z0_ = z0;
  b0_ = b1_ = k_ = S_ = 0;
  if (!(z0 < 0)) return;  // o in the plane: the rectangle is seen edge-on
  // The rectangle's corners in the local frame, and the normals of the planes through o
  // and each edge.
  V v00{x0_, y0_, z0}, v01{x0_, y1_, z0}, v10{x1_, y0_, z0}, v11{x1_, y1_, z0};
  V n0 = vnormalize(vcross(v00, v10));
  V n1 = vnormalize(vcross(v10, v11));
  V n2 = vnormalize(vcross(v11, v01));
  V n3 = vnormalize(vcross(v01, v00));
  double g0 = angle_between(n0, n1), g1 = angle_between(n1, n2);
  double g2 = angle_between(n2, n3), g3 = angle_between(n3, n0);
  b0_ = n0.z;
  b1_ = n2.z;
  k_ = 2 * std::numbers::pi - g2 - g3;
  // Girard: the solid angle is the sum of the internal angles minus 2 pi.
  S_ = std::max(g0 + g1 - k_, 0.0);
}

Vec3 SphericalRectangle::sample(double u1, double u2) const {
  // First the x coordinate: the sub-rectangle [x0, xu] covers the fraction u1 of S.
  double au = u1 * S_ + k_;
  double fu = (std::cos(au) * b0_ - b1_) / std::sin(au);
  double cu = std::copysign(1.0, fu) / std::sqrt(fu * fu + b0_ * b0_);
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
