#include <gtest/gtest.h>

#include "src/core/animation.h"
#include "src/core/sampler.h"

namespace dermis {
namespace {

void expect_near(Vec3 a, Vec3 b, float eps = 1e-4f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

TEST(Quat, MatchesAxisAngleMatrix) {
  Pcg32 rng(4);
  for (int i = 0; i < 100; ++i) {
    Vec3 axis{rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f};
    float deg = rng.uniform() * 720 - 360;
    Quat q = quat_from_axis_angle(axis, deg);
    Transform t = Transform::rotate(deg, axis);
    Vec3 v{0.3f, -0.7f, 1.1f};
    expect_near(rotate(q, v), t.vector(v));
    Transform tq(quat_to_matrix(q), Mat4{});
    expect_near(tq.vector(v), t.vector(v));
    Quat back = quat_from_matrix(t.m);
    expect_near(rotate(back, v), t.vector(v));
  }
}

TEST(Quat, EulerOrderIsXThenYThenZ) {
  Quat q = quat_from_euler_xyz({90, 90, 0});
  // x: +y -> +z; then y: +z -> +x.
  expect_near(rotate(q, {0, 1, 0}), {1, 0, 0});
}

TEST(Quat, SlerpHasConstantAngularSpeed) {
  Quat a = quat_from_axis_angle({0, 0, 1}, 0), b = quat_from_axis_angle({0, 0, 1}, 170);
  for (float t : {0.1f, 0.25f, 0.5f, 0.9f}) {
    Vec3 v = rotate(slerp(a, b, t), {1, 0, 0});
    EXPECT_NEAR(std::atan2(v.y, v.x) * 180 / kPi, 170 * t, 1e-2);
    EXPECT_NEAR(length(v), 1, 1e-5);  // rotation does not shrink
  }
}

TEST(Animation, DecomposeRoundTrips) {
  Trs t{{1, 2, 3}, quat_from_axis_angle({1, 2, 0.5f}, 40), {2, 0.5f, 3}};
  Trs d;
  ASSERT_TRUE(decompose(t.matrix(), d));
  Mat4 a = t.matrix(), b = d.matrix();
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(a.m[i], b.m[i], 1e-4);
  Mat4 shear;
  shear(0, 1) = 0.5f;
  EXPECT_FALSE(decompose(shear, d));
  Mat4 mirror;
  mirror(0, 0) = -1;
  EXPECT_FALSE(decompose(mirror, d));
}

TEST(Animation, LinearAndSmoothHitTheKeys) {
  std::vector<TransformKey> keys{{0, {{0, 0, 0}, {}, {1, 1, 1}}},
                                 {1, {{1, 0, 0}, quat_from_axis_angle({0, 1, 0}, 90), {1, 1, 1}}},
                                 {3, {{1, 2, 0}, quat_from_axis_angle({0, 1, 0}, 180), {2, 2, 2}}}};
  for (auto interp : {Interpolation::Linear, Interpolation::Smooth}) {
    AnimatedTransform a(keys, interp);
    for (const auto& k : keys) expect_near(a.evaluate(k.time).translate, k.value.translate);
    expect_near(a.evaluate(-5).translate, {0, 0, 0});
    expect_near(a.evaluate(10).scale, {2, 2, 2});
    Trs mid = a.evaluate(2);
    EXPECT_NEAR(std::sqrt(dot(mid.rotate, mid.rotate)), 1, 1e-5);
  }
  AnimatedTransform lin(keys, Interpolation::Linear);
  expect_near(lin.evaluate(0.5f).translate, {0.5f, 0, 0});
  expect_near(rotate(lin.evaluate(0.5f).rotate, {1, 0, 0}), rotate(quat_from_axis_angle({0, 1, 0}, 45), {1, 0, 0}));
  // Smooth: C1 at the middle key (velocity from both sides agrees), unlike linear.
  AnimatedTransform sm(keys, Interpolation::Smooth);
  float h = 1e-3f;
  Vec3 vl = (sm.evaluate(1).translate - sm.evaluate(1 - h).translate) / h;
  Vec3 vr = (sm.evaluate(1 + h).translate - sm.evaluate(1).translate) / h;
  expect_near(vl, vr, 2e-2f);
  Vec3 ll = (lin.evaluate(1).translate - lin.evaluate(1 - h).translate) / h;
  Vec3 lr = (lin.evaluate(1 + h).translate - lin.evaluate(1).translate) / h;
  EXPECT_GT(length(ll - lr), 0.5f);
}

}  // namespace
}  // namespace dermis

namespace dermis {
namespace {

TEST(Trs, AnalyticInverseMatchesTheGeneralInverse) {
  Pcg32 rng(17);
  for (int i = 0; i < 200; ++i) {
    Trs t;
    t.translate = {rng.uniform() * 20 - 10, rng.uniform() * 20 - 10, rng.uniform() * 20 - 10};
    t.rotate = quat_from_axis_angle(normalize(Vec3{rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f}),
                                    rng.uniform() * 360);
    t.scale = {0.1f + rng.uniform() * 3, (rng.uniform() < 0.5f ? -1.0f : 1.0f) * (0.1f + rng.uniform() * 3),
               0.1f + rng.uniform() * 3};
    Transform a = t.transform(), b = Transform::from_matrix(t.matrix());
    for (int k = 0; k < 16; ++k) {
      EXPECT_NEAR(a.m.m[size_t(k)], b.m.m[size_t(k)], 1e-5f);
      EXPECT_NEAR(a.inv.m[size_t(k)], b.inv.m[size_t(k)], 2e-4f * (1 + std::abs(b.inv.m[size_t(k)])));
    }
  }
  // A scale interpolated through zero still has a finite inverse.
  Trs z;
  z.scale = {0, 1, 1};
  Transform t = z.transform();
  for (float v : t.inv.m) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace dermis
