// Area lights in the ray scene: quads and spheres are found by queries that include
// lights, only from their emitting side, at the analytic distance, and never by queries
// for surfaces alone; a skipped light does not occlude; a surface in front of a light
// still hides it.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/accel.h"
#include "src/core/sampler.h"

namespace dermis {
namespace {

LightShape quad_shape(Vec3 corner, Vec3 eu, Vec3 ev, bool two_sided, int light) {
  LightShape s;
  s.kind = LightShape::Kind::Quad;
  s.corner = corner;
  s.edge_u = eu;
  s.edge_v = ev;
  s.two_sided = two_sided;
  s.light = light;
  return s;
}

LightShape sphere_shape(Vec3 c, float r, int light) {
  LightShape s;
  s.kind = LightShape::Kind::Sphere;
  s.center = c;
  s.radius = r;
  s.light = light;
  return s;
}

TriangleMesh floor_mesh(float y) {
  TriangleMesh m;
  m.name = "floor";
  m.positions = {{-5, y, -5}, {5, y, -5}, {5, y, 5}, {-5, y, 5}};
  m.indices = {0, 2, 1, 0, 3, 2};
  return m;
}

constexpr HitScope kAll = HitScope::SurfacesAndLights;

TEST(LightGeometry, QuadsAreHitFromTheirEmittingSideOnly) {
  Accel a;
  a.add(floor_mesh(0));
  a.commit();
  // Light 3 faces down (cross(u, v) = -y), light 5 is two-sided, a parallelogram.
  a.set_lights({quad_shape({-1, 2, -1}, {2, 0, 0}, {0, 0, 2}, false, 3),
                quad_shape({2, 1, 2}, {1, 0, 0}, {0.5f, 0, 1}, true, 5)});
  auto h = a.intersect(Ray{{0.3f, 1, 0.2f}, {0, 1, 0}}, kAll);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->light, 3);
  EXPECT_NEAR(h->t, 1, 1e-6);
  // From above, through its back: the ray passes and finds nothing (up) ...
  EXPECT_FALSE(a.intersect(Ray{{0.3f, 3, 0.2f}, {0, 1, 0}}, kAll));
  // ... and, going down, passes the light and hits the floor.
  h = a.intersect(Ray{{0.3f, 3, 0.2f}, {0, -1, 0}}, kAll);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->light, -1);
  EXPECT_NEAR(h->t, 3, 1e-5);
  // The two-sided parallelogram from both sides, and not outside its slanted edges.
  for (float dy : {1.0f, -1.0f}) {
    h = a.intersect(Ray{{2.8f, 1 - dy, 2.5f}, {0, dy, 0}}, kAll);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->light, 5);
  }
  auto miss = a.intersect(Ray{{2.1f, 1.5f, 2.9f}, {0, -1, 0}}, kAll);  // inside the box, outside the shape
  ASSERT_TRUE(miss);
  EXPECT_EQ(miss->light, -1);
  // Queries for surfaces alone never see lights.
  h = a.intersect(Ray{{0.3f, 1, 0.2f}, {0, 1, 0}});
  EXPECT_FALSE(h);
  EXPECT_FALSE(a.occluded(Ray{{0.3f, 1, 0.2f}, {0, 1, 0}}));
  EXPECT_TRUE(a.occluded(Ray{{0.3f, 1, 0.2f}, {0, 1, 0}}, kAll));
  EXPECT_FALSE(a.occluded(Ray{{0.3f, 1, 0.2f}, {0, 1, 0}}, kAll, 3));         // the light a shadow ray goes to
  EXPECT_FALSE(a.occluded(Ray{{0.3f, 3, 0.2f}, {0, -1, 0}, 0, 2.5f}, kAll));  // through the back
}

TEST(LightGeometry, SpheresAreHitFromOutsideAtTheNearRoot) {
  Accel a;
  a.add(floor_mesh(-10));
  a.commit();
  a.set_lights({sphere_shape({0, 2, 0}, 0.5f, 1), sphere_shape({40, 100, 3}, 0.01f, 2)});
  Pcg32 rng(2);
  for (int i = 0; i < 200; ++i) {
    float x = rng.uniform() * 0.9f - 0.45f, z = rng.uniform() * 0.9f - 0.45f;
    if (x * x + z * z > 0.2f) continue;
    auto h = a.intersect(Ray{{x, 0, z}, {0, 1, 0}}, kAll);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->light, 1);
    EXPECT_NEAR(h->t, 2 - std::sqrt(0.25f - x * x - z * z), 1e-5);
  }
  // From inside a sphere the ray passes through it.
  auto h = a.intersect(Ray{{0, 2.1f, 0}, {0, 1, 0}}, kAll);
  EXPECT_FALSE(h);
  // A small sphere far away is hit at its near side to float precision of the distance.
  Vec3 o{0, 0, 0}, c{40, 100, 3};  // clear of the first sphere
  Vec3 d = normalize(c - o);
  h = a.intersect(Ray{o, d}, kAll);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->light, 2);
  EXPECT_NEAR(h->t, length(c - o) - 0.01f, 2e-4f);
  EXPECT_FALSE(a.intersect(Ray{o, d}));
  EXPECT_TRUE(a.occluded(Ray{o, d}, kAll));
  EXPECT_FALSE(a.occluded(Ray{o, d}, kAll, 2));
  EXPECT_FALSE(a.occluded(Ray{o, d, 0, length(c - o) - 0.02f}, kAll));  // stops short of it
}

TEST(LightGeometry, SurfacesInFrontOfALightHideIt) {
  Accel a;
  a.add(floor_mesh(1));  // between the origin and the light
  a.commit();
  a.set_lights({quad_shape({-1, 2, -1}, {2, 0, 0}, {0, 0, 2}, false, 0)});
  auto h = a.intersect(Ray{{0, 0, 0}, {0, 1, 0}}, kAll);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->light, -1);
  EXPECT_NEAR(h->t, 1, 1e-5);
  // Replacing the lights (a second call) keeps only the new ones.
  a.set_lights({sphere_shape({0, 0.5f, 0}, 0.2f, 7)});
  h = a.intersect(Ray{{0, 0, 0}, {0, 1, 0}}, kAll);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->light, 7);
  EXPECT_FALSE(a.intersect(Ray{{0, 1.5f, 0}, {0, 1, 0}}, kAll));
}

}  // namespace
}  // namespace dermis
