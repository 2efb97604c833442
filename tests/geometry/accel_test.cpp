#include <gtest/gtest.h>

#include <cmath>

#include "geometry/accel.h"
#include "src/core/sampler.h"
#include "src/core/sampling.h"

namespace dermis {
namespace {

TriangleMesh unit_square_z0() {
  TriangleMesh m;
  m.name = "square";
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.corner_uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  return m;
}

/// A latitude-longitude sphere of radius r with its exact normals at the corners.
TriangleMesh normal_sphere(float r, int n = 24) {
  TriangleMesh m;
  m.name = "sphere";
  auto at = [&](int i, int j) {
    float th = kPi * float(i) / float(n), ph = 2 * kPi * float(j) / float(n);
    return Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Vec3 q[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      for (int t : {0, 1, 2, 0, 2, 3}) {
        m.indices.push_back(uint32_t(m.positions.size()));
        m.positions.push_back(q[t] * r);
        m.corner_normals.push_back(q[t]);
      }
    }
  return m;
}

TEST(Accel, CurvatureIsOneOverTheRadiusOnASphereScaledWithItsInstanceZeroWhereFlatUnknownWhenFaceted) {
  // On a sphere the corner normals are the corners over the radius: |dn| / |dp| = 1 / r on
  // every edge, whatever the tessellation.
  // A mesh of a subsurface set has its triangles' curvature computed once (set_probe_set):
  // the same values exactly.
  for (bool in_set : {false, true})
    for (float scale : {1.0f, 3.0f}) {
      Accel a;
      uint32_t id;
      if (scale == 1) {
        id = a.add(normal_sphere(2));
      } else {
        Trs t;
        t.scale = Vec3(scale);
        t.translate = Vec3(0.5f, 0, 0);
        id = a.add_instance(normal_sphere(2), {t, t});  // two equal motion steps: a still instance
      }
      if (in_set) a.set_probe_set(id, 0);
      a.commit();
      Ray r{{0.3f, 0.2f, 20}, {0, 0, -1}};
      auto h = a.intersect(r);
      ASSERT_TRUE(h.has_value());
      const float k = a.curvature(h->mesh, h->prim, r.time);
      EXPECT_NEAR(k, 1 / (2 * scale), 1e-4f / scale) << "scale " << scale;
      if (in_set) {
        Accel b;  // the same mesh outside any set: computed per query
        if (scale == 1) {
          b.add(normal_sphere(2));
        } else {
          Trs t;
          t.scale = Vec3(scale);
          t.translate = Vec3(0.5f, 0, 0);
          b.add_instance(normal_sphere(2), {t, t});
        }
        b.commit();
        for (uint32_t prim = 0; prim < uint32_t(a.mesh(id).triangle_count()); ++prim)
          EXPECT_EQ(a.curvature(id, prim, 0.3f), b.curvature(id, prim, 0.3f)) << prim;
      }
    }
  TriangleMesh flat = unit_square_z0();
  flat.corner_normals.assign(6, Vec3(0, 0, 1));
  TriangleMesh faceted = normal_sphere(2);
  faceted.corner_normals.clear();
  for (TriangleMesh* m : {&flat, &faceted}) {
    Accel a;
    a.add(*m);
    a.commit();
    Ray r{{0.3f, 0.2f, 20}, {0, 0, -1}};
    auto h = a.intersect(r);
    ASSERT_TRUE(h.has_value());
    EXPECT_EQ(a.curvature(h->mesh, h->prim, r.time), m == &flat ? 0.0f : -1.0f) << m->name;  // faceted: unknown
  }
}

TEST(Accel, HitsSquareAtTheRightDistanceAndUv) {
  Accel a;
  a.add(unit_square_z0());
  a.commit();
  Pcg32 rng(9);
  for (int i = 0; i < 1000; ++i) {
    float x = rng.uniform() * 1.8f - 0.9f, y = rng.uniform() * 1.8f - 0.9f;
    Ray r{{x, y, 3}, {0, 0, -1}};
    auto h = a.intersect(r);
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(h->t, 3, 1e-5);
    SurfacePoint sp = a.surface(*h, r);
    EXPECT_NEAR(sp.p.x, x, 1e-5);
    EXPECT_NEAR(sp.p.y, y, 1e-5);
    EXPECT_NEAR(sp.uv.x, (x + 1) / 2, 1e-5);
    EXPECT_NEAR(sp.uv.y, (y + 1) / 2, 1e-5);
    EXPECT_NEAR(std::abs(sp.ng.z), 1, 1e-6);
    EXPECT_TRUE(a.occluded(r));
  }
  EXPECT_FALSE(a.intersect(Ray{{2, 0, 3}, {0, 0, -1}}).has_value());
  Ray short_ray{{0, 0, 3}, {0, 0, -1}, 0, 2.5f};
  EXPECT_FALSE(a.occluded(short_ray));
}

TEST(Accel, ClosestOfTwoMeshes) {
  Accel a;
  TriangleMesh near = unit_square_z0(), far = unit_square_z0();
  far.transform(Transform::translate({0, 0, -2}));
  uint32_t id_far = a.add(std::move(far));
  uint32_t id_near = a.add(std::move(near));
  a.commit();
  auto h = a.intersect(Ray{{0.1f, 0.2f, 1}, {0, 0, -1}});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->mesh, id_near);
  EXPECT_NEAR(h->t, 1, 1e-5);
  h = a.intersect(Ray{{0.1f, 0.2f, -1}, {0, 0, -1}});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->mesh, id_far);
}

}  // namespace
}  // namespace dermis
