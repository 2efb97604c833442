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
  S_ = solid_angle_of(x0_, x1_, y0_, y1_, z0, l_);
}

void SphericalRectangle::corner_cosines(Vec3 n, double c[4]) const {
  const double nx = n.x * x_.x + n.y * x_.y + n.z * x_.z, ny = n.x * y_.x + n.y * y_.y + n.z * y_.z;
  const double nz = n.x * z_.x + n.y * z_.y + n.z * z_.z;
  const double xs[4] = {x0_, x1_, x0_, x1_}, ys[4] = {y0_, y0_, y1_, y1_};
  for (int k = 0; k < 4; ++k) c[k] = (xs[k] * nx + ys[k] * ny + z0_ * nz) / l_[k];
}

double SphericalRectangle::solid_angle_of(double x0, double x1, double y0, double y1, double z0, double* l) {
  // The solid angle as two triangles by Van Oosterom and Strackee's formula ("The Solid
  // Angle of a Plane Triangle", IEEE TBME 1983): tan(W/2) = |a.(b x c)| /
  // (abc + (a.b)c + (a.c)b + (b.c)a); no acos and no cancellation for small angles. In the
  // local frame the corners are (x0|x1, y0|y1, z0), so the triple products have closed
  // forms. Double precision: in float the sum is off by 6e-5 where it nears 2 pi (a point
  // just above the light).
  const double l00 = std::sqrt(x0 * x0 + y0 * y0 + z0 * z0), l01 = std::sqrt(x0 * x0 + y1 * y1 + z0 * z0);
  const double l10 = std::sqrt(x1 * x1 + y0 * y0 + z0 * z0), l11 = std::sqrt(x1 * x1 + y1 * y1 + z0 * z0);
  if (l) l[0] = l00, l[1] = l10, l[2] = l01, l[3] = l11;
  auto dotd = [&](double ax, double ay, double bx, double by) { return ax * bx + ay * by + z0 * z0; };
  // Triangle (v00, v10, v11): v00 . (v10 x v11) = z0 (x1 - x0)(y1 - y0) up to sign; the same
  // for (v00, v11, v01).
  const double n = std::abs(z0 * (x1 - x0) * (y1 - y0));  // both triangles' numerator
  const double d1 = l00 * l10 * l11 + dotd(x0, y0, x1, y0) * l11 + dotd(x0, y0, x1, y1) * l10 +
                    dotd(x1, y0, x1, y1) * l00;
  const double d2 = l00 * l11 * l01 + dotd(x0, y0, x1, y1) * l01 + dotd(x0, y0, x0, y1) * l11 +
                    dotd(x1, y1, x0, y1) * l00;
  // Each triangle's half angle W/2 is the argument of d + i n; the two add as the product's
  // argument, one atan2 for both (n >= 0 and the sum is at most pi: a rectangle seen from one
  // side subtends at most 2 pi).
  double half = std::atan2(n * d2 + n * d1, d1 * d2 - n * n);
  if (half < 0) half += 2 * std::numbers::pi;  // a sum at pi with its sine rounded below 0
  return 2 * half;
}

void SphericalRectangle::edge_sines(double dd2, double& h0, double& h1) const {
  h0 = y0_ / std::sqrt(dd2 + y0_ * y0_);
  h1 = y1_ / std::sqrt(dd2 + y1_ * y1_);
}

bool SphericalRectangle::invert(Vec3 d, double& u1, double& u2) const {
  const double dx = d.x * x_.x + d.y * x_.y + d.z * x_.z, dy = d.x * y_.x + d.y * y_.y + d.z * y_.z;
  const double dz = d.x * z_.x + d.y * z_.y + d.z * z_.z;
  if (!(S_ > 0) || !(dz < 0)) return false;  // the plane is at z0 < 0
  const double t = z0_ / dz;
  const double xu = std::clamp(t * dx, x0_, x1_), yv = std::clamp(t * dy, y0_, y1_);
  u1 = xu > x0_ ? std::clamp(solid_angle_of(x0_, xu, y0_, y1_, z0_) / S_, 0.0, 1.0) : 0.0;
  const double dd2 = xu * xu + z0_ * z0_;
  double h0, h1;
  edge_sines(dd2, h0, h1);
  const double hv = yv / std::sqrt(dd2 + yv * yv);
  u2 = h1 > h0 ? std::clamp((hv - h0) / (h1 - h0), 0.0, 1.0) : 0.0;
  return true;
}

Vec3 SphericalRectangle::sample(double u1, double u2) const {
  // The normals of the planes through o and the edges at x0 (n0: the y0 edge's, n2: the
  // y1 edge's, n3: the x0 edge's); the internal angles g2, g3 at the x0 edge give
  // k = 2 pi - g2 - g3 (Ureña et al., section 3), used here through its cosine and sine
  // only (no acos). The corners are (x0|x1, y0|y1, z0) in the local frame, so the normals
  // have closed forms: n0 = (0, z0, -y0) / l0, n2 = (0, -z0, y1) / l2, n3 = (z0, 0, -x0) / l3.
  const double z2 = z0_ * z0_;
  const double l0 = std::sqrt(z2 + y0_ * y0_), l2 = std::sqrt(z2 + y1_ * y1_), l3 = std::sqrt(z2 + x0_ * x0_);
  // cos g2 = -n2.n3 = x0 y1 / (l2 l3), cos g3 = -n3.n0 = -x0 y0 / (l3 l0); their sines follow
  // from 1 - cos^2 in closed form: |z0| times the distance from o to the corner (x0, y1), resp.
  // (x0, y0), over the same product (no square root of a difference).
  const double i23 = 1 / (l2 * l3), i30 = 1 / (l3 * l0);
  const double c2 = std::clamp(x0_ * y1_ * i23, -1.0, 1.0), c3 = std::clamp(-x0_ * y0_ * i30, -1.0, 1.0);
  const double s2 = std::min(std::abs(z0_) * l_[2] * i23, 1.0), s3 = std::min(std::abs(z0_) * l_[0] * i30, 1.0);
  const double cos_k = c2 * c3 - s2 * s3, sin_k = -(s2 * c3 + c2 * s3);
  const double i0 = 1 / l0;
  const double b0 = -y0_ * i0, b1 = y1_ / l2;  // n0.z, n2.z
  // First the x coordinate: the sub-rectangle [x0, xu] covers the fraction u1 of S, at the
  // angle au = u1 S + k.
  const double cs = std::cos(u1 * S_), sn = std::sin(u1 * S_);
  const double cos_au = cs * cos_k - sn * sin_k, sin_au = sn * cos_k + cs * sin_k;
  const double fu = (cos_au * b0 - b1) / sin_au;
  // The paper's cu = sign(fu) / sqrt(fu^2 + b0^2) and xu = -cu z0 / sqrt(1 - cu^2) in one
  // step: 1 - b0^2 = (z0 / l0)^2, so xu = -sign(fu) z0 / sqrt(fu^2 - (z0 / l0)^2).
  double xu;
  if (std::isnan(fu)) {
    xu = 0;  // sin(au) = 0 with a zero numerator: the middle
  } else {
    const double zl = z0_ * i0, q = fu * fu - zl * zl;
    // q <= 0: |cu| reached 1, xu is infinite on fu's side (clamped to that edge below).
    xu = q > 0 ? -std::copysign(1.0, fu) * z0_ / std::sqrt(q) : (std::signbit(fu) ? x0_ : x1_);
  }
  xu = std::clamp(xu, x0_, x1_);
  // Then y along the segment at xu, uniform in the sine of its elevation.
  const double dd2 = xu * xu + z2;
  double h0, h1;
  edge_sines(dd2, h0, h1);
  const double hv = h0 + u2 * (h1 - h0);
  const double hv2 = hv * hv;
  double yv = hv2 < 1 - 1e-12 ? hv * std::sqrt(dd2 / (1 - hv2)) : y1_;
  yv = std::clamp(yv, y0_, y1_);
  return {float(o_.x + xu * x_.x + yv * y_.x + z0_ * z_.x), float(o_.y + xu * x_.y + yv * y_.y + z0_ * z_.y),
          float(o_.z + xu * x_.z + yv * y_.z + z0_ * z_.z)};
}

}  // namespace dermis
