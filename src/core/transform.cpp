#include "src/core/transform.h"

#include <cmath>
#include <stdexcept>

namespace dermis {

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += double(a(i, k)) * double(b(k, j));
      r(i, j) = float(s);
    }
  return r;
}

Mat4 transpose(const Mat4& a) {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r(i, j) = a(j, i);
  return r;
}

bool invert4(const double a[4][4], double out[4][4], double min_pivot, double* det) {
  // Gauss-Jordan with partial pivoting.
  double m[4][8];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 8; ++j) m[i][j] = j < 4 ? a[i][j] : (j - 4 == i ? 1.0 : 0.0);
  double d_all = 1;
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
    if (std::abs(m[piv][c]) <= min_pivot) return false;
    if (piv != c) {
      for (int j = 0; j < 8; ++j) std::swap(m[c][j], m[piv][j]);
      d_all = -d_all;
    }
    d_all *= m[c][c];
    double d = 1.0 / m[c][c];
    for (int j = 0; j < 8; ++j) m[c][j] *= d;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      double f = m[r][c];
      if (f == 0) continue;
      for (int j = 0; j < 8; ++j) m[r][j] -= f * m[c][j];
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out[i][j] = m[i][j + 4];
  if (det) *det = d_all;
  return true;
}

bool invert(const Mat4& a, Mat4& out) {
  double in[4][4], inv[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) in[i][j] = a(i, j);
  // why 1e-12 inclusive: a pivot below it is singular (the documented rule).
  if (!invert4(in, inv, std::nextafter(1e-12, 0.0))) return false;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out(i, j) = float(inv[i][j]);
  return true;
}

Transform Transform::from_matrix(const Mat4& m) {
  Mat4 inv;
  if (!invert(m, inv)) throw std::invalid_argument("matrix is singular");
  return {m, inv};
}

Transform Transform::translate(Vec3 t) {
  Mat4 m, i;
  m(0, 3) = t.x;
  m(1, 3) = t.y;
  m(2, 3) = t.z;
  i(0, 3) = -t.x;
  i(1, 3) = -t.y;
  i(2, 3) = -t.z;
  return {m, i};
}

Transform Transform::scale(Vec3 s) {
  if (s.x == 0 || s.y == 0 || s.z == 0) throw std::invalid_argument("scale has a zero component");
  Mat4 m, i;
  m(0, 0) = s.x;
  m(1, 1) = s.y;
  m(2, 2) = s.z;
  i(0, 0) = 1 / s.x;
  i(1, 1) = 1 / s.y;
  i(2, 2) = 1 / s.z;
  return {m, i};
}

Transform Transform::rotate(float degrees, Vec3 axis) {
  Vec3 a = normalize(axis);
  double th = double(degrees) * 3.14159265358979323846 / 180.0;
  double c = std::cos(th), s = std::sin(th), t = 1 - c;
  Mat4 m;
  m(0, 0) = float(t * a.x * a.x + c);
  m(0, 1) = float(t * a.x * a.y - s * a.z);
  m(0, 2) = float(t * a.x * a.z + s * a.y);
  m(1, 0) = float(t * a.x * a.y + s * a.z);
  m(1, 1) = float(t * a.y * a.y + c);
  m(1, 2) = float(t * a.y * a.z - s * a.x);
  m(2, 0) = float(t * a.x * a.z - s * a.y);
  m(2, 1) = float(t * a.y * a.z + s * a.x);
  m(2, 2) = float(t * a.z * a.z + c);
  return {m, transpose(m)};
}

Transform Transform::look_at(Vec3 eye, Vec3 target, Vec3 up) {
  Vec3 back = normalize(eye - target);  // camera +z points away from the target
  Vec3 right = cross(up, back);
  if (length(right) < 1e-6f) throw std::invalid_argument("look_at: up is parallel to the view direction");
  right = normalize(right);
  Vec3 u = cross(back, right);
  Mat4 m;
  for (int r = 0; r < 3; ++r) {
    m(r, 0) = right[r];
    m(r, 1) = u[r];
    m(r, 2) = back[r];
    m(r, 3) = eye[r];
  }
  return from_matrix(m);
}

Vec3 Transform::point(Vec3 p) const {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2) * p.z + m(0, 3),
          m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2) * p.z + m(1, 3),
          m(2, 0) * p.x + m(2, 1) * p.y + m(2, 2) * p.z + m(2, 3)};
}

Vec3 Transform::vector(Vec3 v) const {
  return {m(0, 0) * v.x + m(0, 1) * v.y + m(0, 2) * v.z, m(1, 0) * v.x + m(1, 1) * v.y + m(1, 2) * v.z,
          m(2, 0) * v.x + m(2, 1) * v.y + m(2, 2) * v.z};
}

Vec3 Transform::normal(Vec3 n) const {
  return {inv(0, 0) * n.x + inv(1, 0) * n.y + inv(2, 0) * n.z, inv(0, 1) * n.x + inv(1, 1) * n.y + inv(2, 1) * n.z,
          inv(0, 2) * n.x + inv(1, 2) * n.y + inv(2, 2) * n.z};
}

Vec3 Transform::project(Vec3 p) const {
  float w = m(3, 0) * p.x + m(3, 1) * p.y + m(3, 2) * p.z + m(3, 3);
  Vec3 q = point(p);
  return w != 0 ? q / w : q;
}

}  // namespace dermis
