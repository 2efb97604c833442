// Subdivision objects through build_render_scene: closed cages stay closed (uniform and
// adaptive dicing at the frame's camera), a deforming cage sequence is hit where the limit
// surface of the cage interpolated at the ray's time is, a rigidly moving subdivided
// object is hit where its transform at that time puts it, and bad input names the object.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"
#include "src/core/sampler.h"
#include "src/core/sampling.h"
#include "src/render/render_scene.h"

namespace fs = std::filesystem;

namespace dermis {
namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dermis_subdiv_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The cube [-1,1]^3 cage of tests/scenes/meshes/cage_cube.obj: 8 vertices, 6 quads wound
/// counter-clockwise from outside, one UV square per face.
std::vector<Vec3> cube_positions() {
  return {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
}

std::string write_cube_cage(const fs::path& path, const std::vector<Vec3>& p, const std::string& extra = "") {
  std::ofstream f(path);
  for (Vec3 v : p) f << "v " << v.x << " " << v.y << " " << v.z << "\n";
  f << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
       "f 5/1 6/2 7/3 8/4\nf 2/1 1/2 4/3 3/4\nf 6/1 2/2 3/3 7/4\nf 1/1 5/2 8/3 4/4\nf 8/1 7/2 3/3 4/4\n"
       "f 1/1 2/2 6/3 5/4\n"
    << extra;
  return path.string();
}

/// Camera on +z at `distance` looking at the origin, 64x64 pixels, 30 degree fov.
Shot base_shot(float distance = 10) {
  Shot shot;
  shot.render.width = 64;
  shot.render.height = 64;
  shot.render.spp = 1;
  shot.camera.fov_degrees = 30;
  shot.camera.camera_to_world = Transform::look_at({0, 0, distance}, {0, 0, 0}, {0, 1, 0});
  shot.materials.push_back(MaterialDesc{});
  return shot;
}

ObjectDesc subdiv_object(const std::string& name, const std::string& mesh, SubdivSettings s) {
  ObjectDesc o;
  o.name = name;
  o.mesh = mesh;
  o.subdiv = s;
  return o;
}

SubdivSettings uniform(int level) {
  SubdivSettings s;
  s.level = level;
  return s;
}

SubdivSettings adaptive(float pixels, int max_level) {
  SubdivSettings s;
  s.max_edge_pixels = pixels;
  s.max_level = max_level;
  return s;
}

auto no_images = [](const std::string&) -> Image { throw std::runtime_error("no images"); };

/// Undirected edges of an index buffer used by other than exactly two triangles.
size_t unpaired_edges(const std::vector<uint32_t>& indices) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (size_t t = 0; t + 2 < indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(indices[t + size_t(k)], indices[t + size_t(k + 1) % 3])];
  size_t bad = 0;
  for (const auto& [edge, n] : uses) bad += n != 2;
  return bad;
}

/// Rays at `time` from random points within 0.3 of `centre`, in random directions, that
/// find no surface.
int escaping_rays(const Accel& accel, int n, Vec3 centre, float time) {
  Pcg32 rng(7);
  int escaped = 0;
  for (int i = 0; i < n; ++i) {
    Vec3 o = centre + square_to_uniform_sphere({rng.uniform(), rng.uniform()}) * (0.3f * rng.uniform());
    Vec3 d = square_to_uniform_sphere({rng.uniform(), rng.uniform()});
    if (!accel.intersect(Ray{o, d, 0, 1e9f, time})) ++escaped;
  }
  return escaped;
}

std::string error_of(const Shot& shot, int frame = 1) {
  try {
    build_render_scene(shot, frame, no_images);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SubdivRender, ClosedCageStaysClosedUniformAndAdaptive) {
  fs::path d = temp_dir("closed");
  std::string cage = write_cube_cage(d / "cube.obj", cube_positions(), "t crease 2/1/0 4 5 2\nt corner 1/1/0 2 3\n");
  Shot shot = base_shot(4);
  shot.objects.push_back(subdiv_object("uniform", cage, uniform(3)));
  // why: a camera 4 units away sees the near face larger than the far one, so adaptive
  // dicing gives cage edges different rates: the case that could crack.
  ObjectDesc ad = subdiv_object("adaptive", cage, adaptive(3, 6));
  ad.object_to_world = Transform::translate({0, 0, -0.5f}) * Transform::rotate(30, {1, 1, 0});
  shot.objects.push_back(ad);
  for (int which = 0; which < 2; ++which) {
    SCOPED_TRACE(which == 0 ? "uniform" : "adaptive");
    Shot one = shot;
    one.objects = {shot.objects[size_t(which)]};
    auto scene = build_render_scene(one, 1, no_images);
    const TriangleMesh& m = scene->accel.mesh(0);
    EXPECT_GT(m.triangle_count(), 200u);
    EXPECT_EQ(unpaired_edges(m.indices), 0u);
    EXPECT_EQ(m.corner_normals.size(), m.indices.size());  // limit normals per corner
    EXPECT_EQ(m.corner_uvs.size(), m.indices.size());      // the cage's UVs, per corner
    Vec3 centre = which == 0 ? Vec3{0, 0, 0} : Vec3{0, 0, -0.5f};
    EXPECT_EQ(escaping_rays(scene->accel, 20000, centre, 0.5f), 0);
  }
}

TEST(SubdivRender, AdaptiveDicingFollowsTheFramesCamera) {
  fs::path d = temp_dir("adaptive");
  std::string cage = write_cube_cage(d / "cube.obj", cube_positions());
  auto triangles = [&](float distance, int width) {
    Shot shot = base_shot(distance);
    shot.render.width = shot.render.height = width;
    shot.objects.push_back(subdiv_object("cube", cage, adaptive(2, 8)));
    return build_render_scene(shot, 1, no_images)->triangle_count;
  };
  size_t near = triangles(4, 64), far = triangles(40, 64), big = triangles(40, 640);
  EXPECT_GT(near, 4 * far);  // closer: longer projected edges, more segments
  EXPECT_GT(big, 4 * far);   // more pixels: the same
  // All of the cage behind the camera: every edge counts as long and gets max_level.
  Shot behind = base_shot(10);
  behind.camera.camera_to_world = Transform::look_at({0, 0, 10}, {0, 0, 20}, {0, 1, 0});
  behind.objects.push_back(subdiv_object("cube", cage, adaptive(2, 3)));
  Shot level3 = base_shot(10);
  level3.objects.push_back(subdiv_object("cube", cage, uniform(3)));
  EXPECT_EQ(build_render_scene(behind, 1, no_images)->triangle_count,
            build_render_scene(level3, 1, no_images)->triangle_count);
}

/// Frame 1 of a cage sequence and frame 2: stretched in x, one corner pulled out.
std::vector<Vec3> deformed_positions() {
  std::vector<Vec3> p = cube_positions();
  for (Vec3& v : p) v.x *= 1.5f;
  p[6] = {2, 1.8f, 2.5f};
  p[5].z = 1.8f;
  return p;
}

TEST(SubdivRender, DeformingSequenceIsHitOnTheLimitSurfaceOfTheCageAtTheRayTime) {
  fs::path d = temp_dir("deform");
  std::vector<Vec3> p1 = cube_positions(), p2 = deformed_positions();
  write_cube_cage(d / "c.0001.obj", p1, "t crease 2/1/0 4 5 3\n");
  write_cube_cage(d / "c.0002.obj", p2, "t crease 2/1/0 4 5 3\n");
  Shot shot = base_shot();
  shot.camera.shutter_open = 0;
  shot.camera.shutter_close = 1;  // frame 1: the interval [1, 2]
  for (int samples : {2, 3}) {
    SCOPED_TRACE("motion_samples " + std::to_string(samples));
    ObjectDesc o = subdiv_object("blob", (d / "c.####.obj").string(), uniform(3));
    o.mesh_sequence = true;
    o.motion_samples = samples;
    Shot s = shot;
    s.objects = {o};
    auto scene = build_render_scene(s, 1, no_images);
    const TriangleMesh& m = scene->accel.mesh(0);
    ASSERT_EQ(m.time_steps(), size_t(samples));
    // The reference: a fresh tessellation of the cage interpolated at the ray's time.
    Cage cage = read_cage_obj((d / "c.0001.obj").string(), "blob");
    Tessellator reference(cage, uniform(3));
    for (float t : {0.0f, 0.25f, 0.5f, 0.8f, 1.0f}) {
      std::vector<Vec3> pose(p1.size());
      for (size_t i = 0; i < pose.size(); ++i) pose[i] = lerp(t, p1[i], p2[i]);
      Accel at_t;
      TriangleMesh ref = reference.evaluate(pose);
      ASSERT_EQ(ref.indices, m.indices);  // one tessellation for every step
      at_t.add(ref);
      at_t.commit();
      // why: inside +-0.6 every pose covers the ray (the limit cube is rounded, about +-0.8).
      for (Vec2 xy : {Vec2{0.3f, 0.4f}, Vec2{0.55f, 0.55f}, Vec2{-0.5f, 0.1f}, Vec2{0.45f, -0.6f}}) {
        Ray r{{xy.x, xy.y, 10}, {0, 0, -1}, 0, 1e9f, t};
        auto hit = scene->accel.intersect(r);
        auto want = at_t.intersect(r);
        ASSERT_TRUE(hit && want) << t << " at " << xy.x << ", " << xy.y;
        // why: limit evaluation is linear in the cage, so the steps' linear blend is the
        // limit surface of the blended cage; only float round-off remains.
        EXPECT_NEAR(hit->t, want->t, 2e-4) << "t " << t << " at " << xy.x << ", " << xy.y;
        // Shading normals are exact at the steps (between them they are blended).
        bool at_step = std::abs(t * float(samples - 1) - std::round(t * float(samples - 1))) < 1e-6f;
        if (at_step) {
          Vec3 n = scene->accel.surface(*hit, r).ns, nw = at_t.surface(*want, r).ns;
          EXPECT_GT(dot(n, nw), 0.99999f) << "t " << t;
        }
      }
    }
    // The negative case: the surface does move along these rays during the shutter.
    Ray r0{{0.55f, 0.55f, 10}, {0, 0, -1}, 0, 1e9f, 0}, r1 = r0;
    r1.time = 1;
    EXPECT_GT(scene->accel.intersect(r0)->t - scene->accel.intersect(r1)->t, 0.3f);
  }
}

TEST(SubdivRender, CageSequenceTopologyChangeNamesBothFilesAndCounts) {
  fs::path d = temp_dir("topology");
  write_cube_cage(d / "c.0001.obj", cube_positions());
  std::vector<Vec3> more = cube_positions();
  more.push_back({0, 0, 0});
  write_cube_cage(d / "c.0002.obj", more);
  Shot shot = base_shot();
  shot.camera.shutter_close = 0.5f;
  ObjectDesc o = subdiv_object("blob", (d / "c.####.obj").string(), uniform(2));
  o.mesh_sequence = true;
  shot.objects.push_back(o);
  std::string m = error_of(shot);
  EXPECT_NE(m.find("c.0001.obj"), std::string::npos) << m;
  EXPECT_NE(m.find("c.0002.obj"), std::string::npos) << m;
  EXPECT_NE(m.find("'blob'"), std::string::npos) << m;
  EXPECT_NE(m.find("9 cage vertices"), std::string::npos) << m;
  EXPECT_NE(m.find("has 8"), std::string::npos) << m;
}

TEST(SubdivRender, RigidlyMovingSubdividedObjectIsHitWhereItsTransformPutsIt) {
  fs::path d = temp_dir("rigid");
  std::string cage = write_cube_cage(d / "cube.obj", cube_positions());
  Shot shot = base_shot();
  shot.camera.shutter_open = 0;
  shot.camera.shutter_close = 1;
  ObjectDesc o = subdiv_object("spinner", cage, uniform(3));
  Trs a, b;
  b.translate = {1, 0.5f, 0};
  b.rotate = quat_from_axis_angle({0, 0, 1}, 90);
  o.keys = {{1, a}, {2, b}};
  o.object_to_world = a.transform();
  shot.objects.push_back(o);
  auto scene = build_render_scene(shot, 1, no_images);
  ASSERT_EQ(scene->accel.instance_steps(0).size(), 2u);  // an instance, not baked steps
  TriangleMesh object_space = Tessellator(read_cage_obj(cage, "spinner"), uniform(3)).evaluate();
  EXPECT_EQ(scene->accel.mesh(0).positions, object_space.positions);
  for (float t : {0.0f, 0.3f, 0.5f, 1.0f}) {
    Trs at;
    at.translate = b.translate * t;
    at.rotate = quat_from_axis_angle({0, 0, 1}, 90 * t);
    TriangleMesh ref = object_space;
    ref.transform(at.transform());
    Accel at_t;
    at_t.add(ref);
    at_t.commit();
    for (Vec2 xy : {Vec2{0.2f, 0.1f}, Vec2{1.2f, 0.9f}, Vec2{-0.4f, 0.6f}}) {
      Ray r{{xy.x, xy.y, 10}, {0, 0, -1}, 0, 1e9f, t};
      auto hit = scene->accel.intersect(r);
      auto want = at_t.intersect(r);
      ASSERT_EQ(bool(hit), bool(want)) << t;
      if (!hit) continue;
      EXPECT_NEAR(hit->t, want->t, 2e-4) << "t " << t;
      Vec3 n = scene->accel.surface(*hit, r).ns, nw = at_t.surface(*want, r).ns;
      EXPECT_GT(dot(n, nw), 0.9999f) << "t " << t;
    }
  }
  // Mid-shutter the cube is centred at (0.5, 0.25, 0), turned by 45 degrees, and closed.
  EXPECT_EQ(escaping_rays(scene->accel, 5000, {0.5f, 0.25f, 0}, 0.5f), 0);
  // The negative case: it does move (a ray through its start position misses at the end).
  Ray r{{-0.5f, -0.5f, 10}, {0, 0, -1}, 0, 1e9f, 0};
  EXPECT_TRUE(scene->accel.intersect(r));
  r.time = 1;
  EXPECT_FALSE(scene->accel.intersect(r));
}

TEST(SubdivRender, BudgetAndBadSettingsAreErrorsNamingTheObject) {
  fs::path d = temp_dir("budget");
  std::string cage = write_cube_cage(d / "cube.obj", cube_positions());
  Shot shot = base_shot();
  shot.render.max_triangles = 1000;
  shot.objects.push_back(subdiv_object("heavy", cage, uniform(4)));
  std::string m = error_of(shot);
  EXPECT_NE(m.find("'heavy'"), std::string::npos) << m;
  EXPECT_NE(m.find("level 4"), std::string::npos) << m;
  EXPECT_NE(m.find("3072"), std::string::npos) << m;
  EXPECT_NE(m.find("1000"), std::string::npos) << m;
  shot.objects = {subdiv_object("loopy", cage, [] {
    SubdivSettings s = uniform(1);
    s.scheme = SubdivScheme::loop;
    return s;
  }())};
  m = error_of(shot);
  EXPECT_NE(m.find("'loopy'"), std::string::npos) << m;
  EXPECT_NE(m.find("loop scheme needs triangles"), std::string::npos) << m;
  // Within the budget the same cage builds.
  shot.objects = {subdiv_object("light", cage, uniform(3))};
  EXPECT_EQ(error_of(shot), "");
}

TEST(SubdivRender, SchemeNoneUsesTheCageFacesAndKeepsTheirUvs) {
  fs::path d = temp_dir("none");
  std::string cage = write_cube_cage(d / "cube.obj", cube_positions());
  Shot shot = base_shot();
  SubdivSettings s;
  s.scheme = SubdivScheme::none;
  shot.objects.push_back(subdiv_object("cage", cage, s));
  auto scene = build_render_scene(shot, 1, no_images);
  const TriangleMesh& m = scene->accel.mesh(0);
  EXPECT_EQ(m.triangle_count(), 12u);
  Ray r{{0.25f, 0.5f, 10}, {0, 0, -1}, 0, 1e9f, 0.5f};
  auto hit = scene->accel.intersect(r);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 9, 1e-5);  // the flat cage face z = 1
  Vec2 uv = scene->accel.surface(*hit, r).uv;
  EXPECT_NEAR(uv.x, 0.625f, 1e-5);  // front face: u = (x + 1) / 2, v = (y + 1) / 2
  EXPECT_NEAR(uv.y, 0.75f, 1e-5);
}

}  // namespace
}  // namespace dermis
