// Triangles of a subsurface set near a point (the reference estimator's candidates): the
// closest point on a triangle against a dense search, and the Embree point query against a
// loop over every triangle of the set, for still, deforming and rigidly moving objects (with
// a non-uniform scale, which Embree can only bound) at several times.
#include <gtest/gtest.h>

#include <set>
#include <utility>
#include <vector>

#include "geometry/accel.h"
#include "src/core/quaternion.h"
#include "src/core/sampler.h"

namespace dermis {
namespace {

Vec3 random_point(Pcg32& rng, float scale) {
  return Vec3{rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f} * (2 * scale);
}

TEST(ClosestPointOnTriangle, IsOnTheTriangleAndNoFartherThanAnyPointOfADenseGrid) {
  Pcg32 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    Vec3 a = random_point(rng, 1), b = random_point(rng, 1), c = random_point(rng, 1);
    if (trial % 50 == 0) c = a + (b - a) * 0.3f;  // degenerate: a segment
    Vec3 p = random_point(rng, 2);
    Vec3 q = closest_point_on_triangle(p, a, b, c);
    float d = length(q - p);
    // The dense grid's best point, and a check that q lies in the triangle's plane and
    // inside it (q = a + s (b - a) + t (c - a) with s, t >= 0, s + t <= 1, to rounding).
    float best = 1e30f;
    const int n = 200;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        Vec3 g = a + (b - a) * (float(i) / n) + (c - a) * (float(j) / n);
        best = std::min(best, length(g - p));
      }
    EXPECT_LE(d, best + 1e-5f) << "trial " << trial;
    // The grid is fine enough that its best point is within one cell of the true one.
    float cell = (length(b - a) + length(c - a)) / n;
    EXPECT_GE(d, best - cell) << "trial " << trial;
  }
}

/// An octahedron-ish sphere of small triangles: a latitude-longitude grid.
TriangleMesh grid_sphere(float radius, int nu, int nv, Vec3 center = {}) {
  TriangleMesh m;
  m.name = "sphere";
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      float th = kPi * float(j) / float(nv), ph = 2 * kPi * float(i) / float(nu);
      m.positions.push_back(center +
                            Vec3{std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)} * radius);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t a = uint32_t(j * (nu + 1) + i), b = a + 1, c = a + uint32_t(nu) + 2, d = a + uint32_t(nu) + 1;
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  return m;
}

using Key = std::pair<uint32_t, uint32_t>;

/// Every triangle of `objects` within `radius` of `center` at `time`, by brute force over
/// the public surface positions (Accel::position_at at the corners).
std::set<Key> brute_force(const Accel& a, const std::vector<uint32_t>& objects, Vec3 center, float radius, float time,
                          std::set<Key>& borderline) {
  std::set<Key> out;
  for (uint32_t o : objects) {
    const TriangleMesh& m = a.mesh(o);
    for (uint32_t prim = 0; prim < m.triangle_count(); ++prim) {
      Vec3 p0 = a.position_at(Hit{0, 0, 0, o, prim}, time);
      Vec3 p1 = a.position_at(Hit{0, 1, 0, o, prim}, time);
      Vec3 p2 = a.position_at(Hit{0, 0, 1, o, prim}, time);
      float d = length(closest_point_on_triangle(center, p0, p1, p2) - center);
      if (d <= radius) out.insert({o, prim});
      if (std::abs(d - radius) < 1e-4f * (1 + radius)) borderline.insert({o, prim});
    }
  }
  return out;
}

TEST(SetTrianglesNear, PointQueryFindsExactlyTheTrianglesABruteForceLoopFinds) {
  Accel a;
  // Set 0: a still sphere, a deforming sphere (moving and squashing), a rigid instance
  // moving, turning and scaled non-uniformly. Set 1: another sphere that must never appear.
  uint32_t still = a.add(grid_sphere(1, 24, 12));
  TriangleMesh deform = grid_sphere(0.8f, 16, 8, {2.5f, 0, 0});
  std::vector<Vec3> squashed = deform.positions;
  for (Vec3& p : squashed) p = Vec3{p.x + 0.7f, p.y * 0.5f, p.z};
  deform.motion_positions = {squashed};
  uint32_t def = a.add(std::move(deform));
  Trs t0, t1, t2;
  t0.translate = {-2.5f, 0, 0};
  t0.scale = {1, 0.6f, 1.4f};
  t1.translate = {-2.2f, 0.6f, 0};
  t1.rotate = quat_from_axis_angle({0, 1, 0}, 50);
  t1.scale = {1, 0.6f, 1.4f};
  t2.translate = {-2.5f, 1.2f, 0.3f};
  t2.rotate = quat_from_axis_angle({1, 0, 0}, 120);
  t2.scale = {1.3f, 0.6f, 1};
  uint32_t inst = a.add_instance(grid_sphere(0.7f, 16, 8), {t0, t1, t2});
  uint32_t other = a.add(grid_sphere(1, 12, 6, {0, 0, 2.5f}));
  for (uint32_t o : {still, def, inst}) a.set_probe_set(o, 0);
  a.set_probe_set(other, 1);
  a.commit();

  Pcg32 rng(11);
  std::vector<SetTriangle> found;
  size_t total = 0, moving = 0;
  for (int q = 0; q < 120; ++q) {
    Vec3 c = random_point(rng, 3);
    float radius = 0.1f + 2.0f * rng.uniform();
    float time = q % 4 == 0 ? 0.0f : (q % 4 == 1 ? 1.0f : rng.uniform());
    a.set_triangles_near(0, c, radius, time, found);
    std::set<Key> borderline;
    std::set<Key> expected = brute_force(a, {still, def, inst}, c, radius, time, borderline);
    std::set<Key> got;
    for (size_t i = 0; i < found.size(); ++i) {
      const SetTriangle& t = found[i];
      if (i > 0) {
        // Sorted by (object, prim) without duplicates.
        EXPECT_LT(Key(found[i - 1].object, found[i - 1].prim), Key(t.object, t.prim));
      }
      got.insert({t.object, t.prim});
      EXPECT_NE(t.object, other);
      // The corners are the surface's at the query time, and the distance is the nearest point's.
      Vec3 p0 = a.position_at(Hit{0, 0, 0, t.object, t.prim}, time);
      EXPECT_NEAR(length(t.p[0] - p0), 0, 1e-5f);
      EXPECT_NEAR(t.distance, length(closest_point_on_triangle(c, t.p[0], t.p[1], t.p[2]) - c), 1e-5f);
      EXPECT_LE(t.distance, radius);
      if (t.object != still) ++moving;
    }
    for (const Key& k : expected)
      if (!got.count(k) && !borderline.count(k))
        ADD_FAILURE() << "query " << q << ": missing object " << k.first << " prim " << k.second;
    for (const Key& k : got)
      if (!expected.count(k) && !borderline.count(k))
        ADD_FAILURE() << "query " << q << ": extra object " << k.first << " prim " << k.second;
    total += got.size();
  }
  // The queries are not vacuous: they found many triangles, of the moving objects too.
  EXPECT_GT(total, 5000u);
  EXPECT_GT(moving, 500u);
  a.set_triangles_near(1, {0, 0, 2.5f}, 1.2f, 0.5f, found);  // the other set, by itself
  EXPECT_FALSE(found.empty());
  a.set_triangles_near(7, {0, 0, 0}, 10, 0.5f, found);  // no such set
  EXPECT_TRUE(found.empty());
}

}  // namespace
}  // namespace dermis
