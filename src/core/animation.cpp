#include "src/core/animation.h"

#include <algorithm>
#include <cmath>

namespace dermis {

Mat4 Trs::matrix() const {
  Mat4 r = quat_to_matrix(rotate);
  Mat4 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j) * scale[j];
    m(i, 3) = translate[i];
  }
  return m;
}

Transform Trs::transform() const {
  // M = T R S has the inverse S^-1 R^T T^-1: no general inversion (which costs a pivoted
  // elimination per hit and cannot fail here). A scale component interpolated through zero is
  // held at +-1e-12 so that the inverse stays finite.
  Mat4 r = quat_to_matrix(rotate);
  Vec3 s = scale;
  for (int k = 0; k < 3; ++k)
    if (!(std::abs(s[k]) >= 1e-12f)) s[k] = std::signbit(s[k]) ? -1e-12f : 1e-12f;
  Mat4 m, inv;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m(i, j) = r(i, j) * s[j];
      inv(i, j) = r(j, i) / s[i];
    }
    m(i, 3) = translate[i];
  }
  for (int i = 0; i < 3; ++i)
    inv(i, 3) = -(inv(i, 0) * translate.x + inv(i, 1) * translate.y + inv(i, 2) * translate.z);
  return {m, inv};
}

bool decompose(const Mat4& m, Trs& out) {
  Vec3 c[3];
  for (int j = 0; j < 3; ++j) c[j] = {m(0, j), m(1, j), m(2, j)};
  Vec3 s{length(c[0]), length(c[1]), length(c[2])};
  if (!(s.x > 0 && s.y > 0 && s.z > 0)) return false;
  Mat4 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = c[j][i] / s[j];
  // Shear shows as non-orthogonal columns; a reflection as a negative determinant.
  Vec3 a{r(0, 0), r(1, 0), r(2, 0)}, b{r(0, 1), r(1, 1), r(2, 1)}, d{r(0, 2), r(1, 2), r(2, 2)};
  if (std::abs(dot(a, b)) > 1e-4f || std::abs(dot(a, d)) > 1e-4f || std::abs(dot(b, d)) > 1e-4f) return false;
  if (dot(cross(a, b), d) < 0) return false;
  out.translate = {m(0, 3), m(1, 3), m(2, 3)};
  out.scale = s;
  out.rotate = quat_from_matrix(r);
  return true;
}

AnimatedTransform::AnimatedTransform(std::vector<TransformKey> keys, Interpolation interp)
    : keys_(std::move(keys)), interp_(interp) {
  // Consecutive rotations on the same hemisphere so that interpolation takes short arcs.
  for (size_t i = 1; i < keys_.size(); ++i)
    if (dot(keys_[i].value.rotate, keys_[i - 1].value.rotate) < 0) keys_[i].value.rotate = -keys_[i].value.rotate;
}

namespace {

Trs lerp_trs(const Trs& a, const Trs& b, float t) {
  return {lerp(t, a.translate, b.translate), slerp(a.rotate, b.rotate, t), lerp(t, a.scale, b.scale)};
}

/// Catmull-Rom between p1 and p2 whose knots are the key times t0..t3 (so unevenly spaced
/// keys keep their timing; the knots are not the centripetal ones, which would follow the
/// distances between the values), evaluated by the pyramid of Barry and Goldman (SIGGRAPH
/// 1988); `mix` is lerp for vectors, slerp for quaternions.
template <typename T, typename Mix>
T catmull_rom(const T& p0, const T& p1, const T& p2, const T& p3, float t0, float t1, float t2, float t3, float t,
              Mix mix) {
  auto f = [](float a, float b, float x) { return b > a ? (x - a) / (b - a) : 0.0f; };
  T a1 = mix(p0, p1, f(t0, t1, t)), a2 = mix(p1, p2, f(t1, t2, t)), a3 = mix(p2, p3, f(t2, t3, t));
  T b1 = mix(a1, a2, f(t0, t2, t)), b2 = mix(a2, a3, f(t1, t3, t));
  return mix(b1, b2, f(t1, t2, t));
}

}  // namespace

Trs AnimatedTransform::evaluate(float frame) const {
  if (keys_.empty()) return {};
  if (keys_.size() == 1 || frame <= keys_.front().time) return keys_.front().value;
  if (frame >= keys_.back().time) return keys_.back().value;
  size_t i = size_t(std::upper_bound(keys_.begin(), keys_.end(), frame,
                                     [](float f, const TransformKey& k) { return f < k.time; }) -
                    keys_.begin()) -
             1;
  const TransformKey& k1 = keys_[i];
  const TransformKey& k2 = keys_[i + 1];
  float t = (frame - k1.time) / (k2.time - k1.time);
  if (interp_ == Interpolation::Linear) return lerp_trs(k1.value, k2.value, t);
  // Phantom end keys repeat the end value one interval beyond it, so the curve is defined
  // at both ends.
  TransformKey k0 = i > 0 ? keys_[i - 1] : TransformKey{2 * k1.time - k2.time, k1.value};
  TransformKey k3 = i + 2 < keys_.size() ? keys_[i + 2] : TransformKey{2 * k2.time - k1.time, k2.value};
  auto vmix = [](Vec3 a, Vec3 b, float x) { return lerp(x, a, b); };
  auto qmix = [](Quat a, Quat b, float x) { return slerp(a, b, x); };
  Trs r;
  r.translate = catmull_rom(k0.value.translate, k1.value.translate, k2.value.translate, k3.value.translate, k0.time,
                            k1.time, k2.time, k3.time, frame, vmix);
  r.scale = catmull_rom(k0.value.scale, k1.value.scale, k2.value.scale, k3.value.scale, k0.time, k1.time, k2.time,
                        k3.time, frame, vmix);
  r.rotate = catmull_rom(k0.value.rotate, k1.value.rotate, k2.value.rotate, k3.value.rotate, k0.time, k1.time, k2.time,
                         k3.time, frame, qmix);
  return r;
}

}  // namespace dermis
