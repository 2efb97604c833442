#pragma once
/// Uniform sampling of the solid angle a rectangle subtends from a point: the
/// area-preserving parametrization of spherical rectangles of Ureña, Fajardo and King,
/// "An Area-Preserving Parametrization for Spherical Rectangles", EGSR 2013.
///
/// The rectangle is given by a corner and two perpendicular edges. Seen from the point o,
/// its projection on the unit sphere is a spherical quadrilateral of solid angle S (the
/// sum of its internal angles minus 2 pi). The map takes u in [0,1)^2 to a point of the
/// rectangle whose direction from o is uniformly distributed over that solid angle, so the
/// density is 1/S per steradian.
///
/// Numerics: the paper's S (the sum of the internal angles minus 2 pi) is a small
/// difference of angles near 2 pi. Here S comes from Van Oosterom and Strackee's formula for
/// the two triangles of the rectangle, which has no such cancellation and no acos (the
/// uniform density needs nothing else), and the sampling map and its inverse (for a warped
/// density over u, Light's cosine warp) are computed in double precision. The caller still falls back to area sampling below a small solid
/// angle (kMinSolidAngle), where the two densities are nearly identical anyway and area
/// sampling is cheaper.

#include <optional>

#include "src/core/vec.h"

namespace dermis {

class SphericalRectangle {
 public:
  /// Below this solid angle (steradians) light sampling uses area sampling instead.
  static constexpr double kMinSolidAngle = 1e-6;

  /// The rectangle corner + a*edge_u + b*edge_v (a, b in [0,1]) seen from `o`. The edges
  /// must be perpendicular (the caller checks). The solid angle is 0 when o lies in the
  /// rectangle's plane.
  SphericalRectangle(Vec3 o, Vec3 corner, Vec3 edge_u, Vec3 edge_v);

  /// What does not depend on the point: the rectangle's unit edge directions, their normal
  /// and the edge lengths, computed once per light rather than once per shading point.
  struct Edges {
    double x[3], y[3], z[3];
    double ex_length, ey_length;
    Vec3 corner;
  };
  static Edges edges(Vec3 corner, Vec3 edge_u, Vec3 edge_v);
  /// The same rectangle as the constructor above, from its precomputed edges.
  SphericalRectangle(Vec3 o, const Edges& e);

  /// Solid angle of the rectangle seen from o, in steradians.
  double solid_angle() const { return S_; }
  /// The point of the rectangle whose direction from o is the image of u; uniform in
  /// solid angle. Only meaningful when solid_angle() > 0.
  Vec3 sample(double u1, double u2) const;
  /// The inverse of sample(): the u whose image is the direction `d` from o (which must
  /// meet the rectangle's plane on its far side). u1 is the solid angle of the part of the
  /// rectangle on the x0 side of the point, over S; u2 the point's place between the edges
  /// in the sine of its elevation. False when d does not reach the plane.
  bool invert(Vec3 d, double& u1, double& u2) const;
  /// The cosines between `n` and the directions from o to the corners, in the order
  /// corner, corner + edge_u, corner + edge_v, corner + both (from the corner distances the
  /// solid angle already has). Only meaningful when solid_angle() > 0.
  void corner_cosines(Vec3 n, double c[4]) const;

 private:
  struct D3 {
    double x, y, z;
  };
  /// The solid angle of [x0, x1] x [y0, y1] at height z0 < 0 in the local frame; the
  /// distances from o to the corners (00, 10, 01, 11) into l[4] when asked.
  static double solid_angle_of(double x0, double x1, double y0, double y1, double z0, double* l = nullptr);
  /// The sines of the elevations of the y0 and y1 edges seen along the segment at x, whose
  /// squared distance from o is dd2 = x^2 + z0^2: u2's ends, for sample() and invert() alike.
  void edge_sines(double dd2, double& h0, double& h1) const;
  D3 o_, x_, y_, z_;  // origin and the rectangle's local frame (z points away from o)
  double x0_, x1_, y0_, y1_, z0_;
  double S_;
  /// |(x0|x1, y0|y1, z0)|, the distances to the corners (00, 10, 01, 11): sample()'s sines
  /// and corner_cosines().
  double l_[4] = {0, 0, 0, 0};
};

}  // namespace dermis
