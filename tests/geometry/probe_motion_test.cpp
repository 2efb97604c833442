// Subsurface probes against moving geometry: every way an object can move (a rigid instance
// with quaternion steps, a deforming mesh, both at once), alone or beside a still object of
// the same subsurface set, is found by a probe where it is at the probe's time.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "geometry/accel.h"
#include "src/core/quaternion.h"

namespace dermis {
namespace {

/// A square in the plane z = z0 spanning [x0, x1] x [-1, 1].
TriangleMesh square(float x0, float x1, float z0) {
  TriangleMesh m;
  m.name = "square";
  m.positions = {{x0, -1, z0}, {x1, -1, z0}, {x1, 1, z0}, {x0, 1, z0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

Trs at(Vec3 t) {
  Trs s;
  s.translate = t;
  return s;
}

/// The z of every hit of a probe along -z through (x, 0) at `time`.
std::vector<float> probe_z(const Accel& a, float x, float time) {
  std::vector<Hit> hits;
  a.probe(0, Ray{{x, 0, 5}, {0, 0, -1}, 0, 10, time}, hits);
  std::vector<float> z;
  for (const Hit& h : hits) z.push_back(5 - h.t);
  return z;
}

// Embree runs a per-query context filter only inside scenes created with
// RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION, including the child scene of an instance; a probe
// into a rigidly moving object of a set used to abort in Embree's filter assertion.
TEST(ProbeMotion, ProbeIntoARigidlyMovingInstanceFindsItAtTheProbeTimeWithoutAborting) {
  Accel a;
  // Rises from z = 0 to z = 1 over the shutter, rotating a little about z (rotation about the
  // probe's axis keeps the plane at the same height).
  Trs open = at({0, 0, 0}), close = at({0, 0, 1});
  close.rotate = quat_from_axis_angle({0, 0, 1}, 20);
  uint32_t id = a.add_instance(square(-1, 1, 0), {open, close});
  a.set_probe_set(id, 0);
  a.commit();
  for (float t : {0.0f, 0.3f, 0.5f, 1.0f}) {
    std::vector<float> z = probe_z(a, 0.2f, t);
    ASSERT_EQ(z.size(), 1u) << "time " << t;
    EXPECT_NEAR(z[0], t, 1e-4) << "time " << t;
  }
}

TEST(ProbeMotion, MovingAndStillObjectsOfOneSetAreBothFoundAtTheProbeTime) {
  // The set holds a still square (z = -1), a rigid instance rising 0 -> 1, and a deforming
  // square sinking -2 -> -3, all under the probe; a fourth moving object of another set is
  // never found.
  for (bool deforming_instance : {false, true}) {
    Accel a;
    uint32_t still = a.add(square(-1, 1, -1));
    TriangleMesh rigid = square(-1, 1, 0);
    if (deforming_instance) {
      // A rigid motion on top of a deformation: the local square also bends up at x > 0.
      std::vector<Vec3> bent = rigid.positions;
      for (Vec3& p : bent) p.z += 0.5f;
      rigid.motion_positions = {bent};
    }
    uint32_t inst = a.add_instance(std::move(rigid), {at({0, 0, 0}), at({0, 0, 1})});
    TriangleMesh deform = square(-1, 1, -2);
    std::vector<Vec3> sunk = deform.positions;
    for (Vec3& p : sunk) p.z -= 1;
    deform.motion_positions = {sunk};
    uint32_t def = a.add(std::move(deform));
    uint32_t other = a.add_instance(square(-1, 1, 2), {at({0, 0, 0}), at({0, 0, 0.5f})});
    for (uint32_t o : {still, inst, def}) a.set_probe_set(o, 0);
    a.set_probe_set(other, 1);
    a.commit();
    for (float t : {0.0f, 0.25f, 0.75f, 1.0f}) {
      std::vector<float> z = probe_z(a, 0.1f, t);
      float rigid_z = t + (deforming_instance ? 0.5f * t : 0.0f);
      ASSERT_EQ(z.size(), 3u) << "time " << t;
      EXPECT_NEAR(z[0], rigid_z, 1e-4) << "time " << t;
      EXPECT_NEAR(z[1], -1, 1e-4) << "time " << t;
      EXPECT_NEAR(z[2], -2 - t, 1e-4) << "time " << t;
    }
    // The other set's probe scene sees only its own object, at its own time.
    std::vector<Hit> hits;
    a.probe(1, Ray{{0.1f, 0, 5}, {0, 0, -1}, 0, 10, 1.0f}, hits);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_EQ(hits[0].mesh, other);
    EXPECT_NEAR(5 - hits[0].t, 2.5f, 1e-4);
    // Main-scene rays still see every object, the instance at the ray's time.
    auto h = a.intersect(Ray{{0.1f, 0, 5}, {0, 0, -1}, 0, 10, 0.5f});
    ASSERT_TRUE(h);
    EXPECT_EQ(h->mesh, other);
  }
}

bool inside(Vec3 p, Vec3 lo, Vec3 hi) {
  return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

TEST(ProbeMotion, SetBoundsHoldEveryPointOfTheSetAtEveryTime) {
  // The subsurface probes sample only within the set's bounds (RgbProfile::truncated), so a
  // point of the set outside them would be missed. A rigid instance far from its origin
  // turning 170 degrees between its steps passes, halfway, far outside the boxes of its two
  // ends; a deforming mesh moves between its steps.
  Accel a;
  uint32_t still = a.add(square(-1, 1, 0));
  TriangleMesh deform = square(2, 3, 0);
  std::vector<Vec3> moved = deform.positions;
  for (Vec3& p : moved) p = p + Vec3{0.5f, 2, 1};
  deform.motion_positions = {moved};
  uint32_t def = a.add(deform);
  Trs t0 = at({0, 0, 0}), t1 = at({0, 1, 0});
  t1.rotate = quat_from_axis_angle({0, 0, 1}, 170);
  t1.scale = {1.5f, 1.5f, 1.5f};
  const TriangleMesh far = square(4, 5, 0);
  uint32_t inst = a.add_instance(far, {t0, t1});
  uint32_t other = a.add(square(-1, 1, 30));  // another set: not in set 0's bounds
  for (uint32_t o : {still, def, inst}) a.set_probe_set(o, 0);
  a.set_probe_set(other, 2);
  a.commit();
  Vec3 lo, hi;
  ASSERT_TRUE(a.probe_set_bounds(0, lo, hi));
  EXPECT_LT(hi.z, 30);
  EXPECT_FALSE(a.probe_set_bounds(1, lo, hi));  // a set without objects
  ASSERT_TRUE(a.probe_set_bounds(2, lo, hi));
  EXPECT_EQ(lo.z, 30);
  ASSERT_TRUE(a.probe_set_bounds(0, lo, hi));
  // The ends' boxes of the instance, which its path leaves.
  Vec3 end_lo(std::numeric_limits<float>::infinity()), end_hi(-std::numeric_limits<float>::infinity());
  for (const Trs& t : {t0, t1})
    for (Vec3 p : far.positions) {
      end_lo = vmin(end_lo, t.transform().point(p));
      end_hi = vmax(end_hi, t.transform().point(p));
    }
  bool left_the_ends = false;
  for (int i = 0; i <= 100; ++i) {
    const float time = float(i) / 100;
    for (Vec3 p : a.mesh(still).positions) EXPECT_TRUE(inside(p, lo, hi));
    for (size_t k = 0; k < 4; ++k) {
      Vec3 p = deform.positions[k] * (1 - time) + moved[k] * time;
      EXPECT_TRUE(inside(p, lo, hi)) << "deforming, time " << time;
    }
    const Transform xf = interpolate_steps({t0, t1}, time).transform();
    for (Vec3 p : far.positions) {
      Vec3 w = xf.point(p);
      EXPECT_TRUE(inside(w, lo, hi)) << "instance, time " << time;
      left_the_ends = left_the_ends || !inside(w, end_lo, end_hi);
    }
  }
  EXPECT_TRUE(left_the_ends);  // the case the reach of the instance is for
}

}  // namespace
}  // namespace dermis
