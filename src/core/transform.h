#pragma once
/// 4x4 affine/projective transforms (row-major, column vectors: p' = M p).

#include <array>

#include "src/core/vec.h"

namespace dermis {

struct Mat4 {
  std::array<float, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  float operator()(int r, int c) const { return m[r * 4 + c]; }
  float& operator()(int r, int c) { return m[r * 4 + c]; }
  static Mat4 identity() { return {}; }
  bool operator==(const Mat4&) const = default;
};

Mat4 operator*(const Mat4& a, const Mat4& b);
/// Inverse by Gauss-Jordan elimination with partial pivoting in double precision; returns
/// false for a singular matrix (a pivot below 1e-12).
bool invert(const Mat4& a, Mat4& out);
/// The same elimination on a double 4x4 matrix: false when a pivot's magnitude is at most
/// `min_pivot`; `det`, when given, receives the determinant (for a caller's own
/// conditioning test).
bool invert4(const double a[4][4], double out[4][4], double min_pivot = 1e-12, double* det = nullptr);
Mat4 transpose(const Mat4& a);

struct Transform {
  Mat4 m, inv;
  Transform() = default;
  Transform(const Mat4& m_, const Mat4& inv_) : m(m_), inv(inv_) {}
  /// From a matrix; throws std::invalid_argument when it is singular.
  static Transform from_matrix(const Mat4& m);
  static Transform translate(Vec3 t);
  static Transform scale(Vec3 s);
  /// Rotation of `degrees` about `axis` (right-handed).
  static Transform rotate(float degrees, Vec3 axis);
  /// Camera-to-world for a camera at `eye` looking at `target` (camera looks down -z,
  /// +y up, as in OpenEXR's and most DCCs' camera convention).
  static Transform look_at(Vec3 eye, Vec3 target, Vec3 up);

  Transform operator*(const Transform& b) const { return {m * b.m, b.inv * inv}; }
  Transform inverse() const { return {inv, m}; }
  Vec3 point(Vec3 p) const;
  Vec3 vector(Vec3 v) const;
  /// Normals transform by the inverse transpose.
  Vec3 normal(Vec3 n) const;
  /// Full projective transform of a point (divides by w).
  Vec3 project(Vec3 p) const;
};

}  // namespace dermis
