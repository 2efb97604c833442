// Good shots: every key reaches the description with its value, absent keys get the
// documented defaults, paths resolve relative to the shot file.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tests/scene/shot_test_util.h"

namespace dermis {
namespace {

using test::kPlane;
using test::kScenes;
using test::kSphere;
using test::parse;

void expect_vec(Vec3 a, Vec3 b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

std::string norm(const std::string& p) { return std::filesystem::path(p).lexically_normal().string(); }

TEST(GoodShot, AllKeysParseToTheirValues) {
  Shot s = load_shot(kScenes + "/all_keys.json");
  const RenderSettings& r = s.render;
  EXPECT_EQ(s.path, kScenes + "/all_keys.json");
  EXPECT_EQ(r.width, 320);
  EXPECT_EQ(r.height, 180);
  EXPECT_EQ(r.spp, 4);
  EXPECT_EQ(r.max_depth, 5);
  EXPECT_EQ(r.rr_depth, 2);
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.filter, PixelFilter::Gaussian);
  EXPECT_FLOAT_EQ(r.filter_width, 2.5f);
  EXPECT_EQ(r.output, norm(kScenes + "/out/all_keys/beauty.####.exr"));
  EXPECT_EQ(r.aovs, (std::vector<std::string>{"albedo", "N", "Z"}));
  EXPECT_EQ(r.frame_start, 3);
  EXPECT_EQ(r.frame_end, 5);
  EXPECT_FLOAT_EQ(r.fps, 25);
  EXPECT_EQ(r.light_sampler, LightSampling::Power);

  const CameraDesc& c = s.camera;
  EXPECT_FLOAT_EQ(c.fov_degrees, 30);
  EXPECT_EQ(c.camera_to_world.m, Transform::look_at({0, 2, 6}, {0, 0.5f, 0}, {0, 1, 0}).m);
  EXPECT_FLOAT_EQ(c.aperture_radius, 0.05f);
  EXPECT_FLOAT_EQ(c.focus_distance, 6.2f);
  EXPECT_FLOAT_EQ(c.shutter_open, -0.25f);
  EXPECT_FLOAT_EQ(c.shutter_close, 0.25f);

  ASSERT_EQ(s.lights.size(), 4u);
  const LightDesc& key = s.lights[0];
  EXPECT_EQ(key.type, LightType::Quad);
  EXPECT_EQ(key.name, "key");
  EXPECT_EQ(key.location, "/lights/0");
  EXPECT_EQ(key.color, Rgb(1, 0.9f, 0.8f));
  EXPECT_FLOAT_EQ(key.intensity, 20);  // 10 * 2^exposure(1)
  EXPECT_EQ(key.corner, Vec3(-1, 3, -1));
  EXPECT_EQ(key.edge_u, Vec3(2, 0, 0));
  EXPECT_EQ(key.edge_v, Vec3(0, 0, 2));
  EXPECT_TRUE(key.two_sided);
  const LightDesc& fill = s.lights[1];
  EXPECT_EQ(fill.type, LightType::Sphere);
  EXPECT_EQ(fill.color, Rgb(0.5f));
  EXPECT_FLOAT_EQ(fill.intensity, 2);
  EXPECT_EQ(fill.center, Vec3(3, 2, 1));
  EXPECT_FLOAT_EQ(fill.radius, 0.25f);
  const LightDesc& sun = s.lights[2];
  EXPECT_EQ(sun.type, LightType::Distant);
  EXPECT_EQ(sun.color, Rgb(1));
  expect_vec(sun.direction, {0, -1, 0});  // normalised
  EXPECT_FLOAT_EQ(sun.angle_degrees, 0.53f);
  const LightDesc& sky = s.lights[3];
  EXPECT_EQ(sky.type, LightType::Environment);
  EXPECT_EQ(sky.map, "");
  EXPECT_FLOAT_EQ(sky.rotation_degrees, 90);
  EXPECT_FLOAT_EQ(sky.intensity, 0.5f);

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "skin");
  EXPECT_EQ(s.materials[0].location, "/materials/skin");
  EXPECT_EQ(s.materials[0].type, MaterialType::CoatedDiffuse);
  EXPECT_EQ(s.materials[0].albedo.value, Rgb(0.8f, 0.5f, 0.4f));
  EXPECT_FLOAT_EQ(s.materials[0].roughness.value, 0.35f);
  EXPECT_FLOAT_EQ(s.materials[0].ior, 1.4f);
  EXPECT_EQ(s.materials[1].name, "floor");
  EXPECT_EQ(s.materials[1].type, MaterialType::Diffuse);
  EXPECT_EQ(s.materials[1].albedo.value, Rgb(0.18f));

  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "head");
  EXPECT_EQ(s.objects[0].mesh, norm(kSphere));
  EXPECT_EQ(s.objects[0].material, 0);
  EXPECT_EQ(s.objects[0].location, "/objects/0");
  EXPECT_EQ(s.objects[1].mesh, norm(kPlane));
  EXPECT_EQ(s.objects[1].material, 1);
  expect_vec(s.objects[1].object_to_world.point({0, 0, 0}), {1, 2, 3});
  expect_vec(s.objects[1].object_to_world.point({1, 0, 0}), {6, 2, 3});
  EXPECT_FLOAT_EQ(s.objects[1].object_to_world.inv(0, 0), 0.2f);
  expect_vec(s.objects[2].object_to_world.vector({1, 0, 0}), {std::sqrt(0.5f), std::sqrt(0.5f), 0});

  EXPECT_EQ(s.color.config, "");
  EXPECT_EQ(s.color.working_space, "ACEScg");
  EXPECT_EQ(s.color.display, "sRGB");
  EXPECT_EQ(s.color.view, "ACES 1.0 SDR-video");
}

TEST(GoodShot, AbsentKeysGetTheDocumentedDefaults) {
  Shot s = load_shot(kScenes + "/minimal.json");
  const RenderSettings& r = s.render;
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 360);
  EXPECT_EQ(r.spp, 16);
  EXPECT_EQ(r.max_depth, 8);
  EXPECT_EQ(r.rr_depth, 3);
  EXPECT_EQ(r.seed, 0u);
  EXPECT_EQ(r.filter, PixelFilter::BlackmanHarris);
  EXPECT_FLOAT_EQ(r.filter_width, 3);
  EXPECT_EQ(r.output, norm(kScenes + "/out/frame.####.exr"));  // relative to the shot file
  EXPECT_TRUE(r.aovs.empty());
  EXPECT_EQ(r.frame_start, 1);
  EXPECT_EQ(r.frame_end, 1);
  EXPECT_FLOAT_EQ(r.fps, 24);
  EXPECT_EQ(r.light_sampler, LightSampling::Bvh);

  const CameraDesc& c = s.camera;
  EXPECT_FLOAT_EQ(c.fov_degrees, 40);
  EXPECT_EQ(c.camera_to_world.m, Transform::look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0}).m);
  EXPECT_FLOAT_EQ(c.aperture_radius, 0);
  EXPECT_FLOAT_EQ(c.focus_distance, 5);
  EXPECT_FLOAT_EQ(c.shutter_open, 0);
  EXPECT_FLOAT_EQ(c.shutter_close, 0);

  EXPECT_TRUE(s.lights.empty());
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].type, MaterialType::Diffuse);
  EXPECT_EQ(s.materials[0].albedo.value, Rgb(0.8f));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].name, "object0");
  EXPECT_EQ(s.objects[0].object_to_world.m, Mat4::identity());
  EXPECT_EQ(s.color.config, "");
  EXPECT_EQ(s.color.working_space, "lin_rec709");
  EXPECT_EQ(s.color.display, "sRGB");
  EXPECT_EQ(s.color.view, "Standard");
}

TEST(GoodShot, LightDefaultsPerType) {
  Shot s = parse(R"({"version": 1, "lights": [{"type": "quad"}, {"type": "sphere"}, {"type": "distant"},
                                                {"type": "environment"}]})");
  ASSERT_EQ(s.lights.size(), 4u);
  for (const LightDesc& l : s.lights) {
    EXPECT_EQ(l.color, Rgb(1));
    EXPECT_FLOAT_EQ(l.intensity, 1);
  }
  EXPECT_EQ(s.lights[0].name, "light0");
  EXPECT_EQ(s.lights[0].corner, Vec3(-0.5f, 0, -0.5f));
  EXPECT_EQ(s.lights[0].edge_u, Vec3(1, 0, 0));
  EXPECT_EQ(s.lights[0].edge_v, Vec3(0, 0, 1));
  EXPECT_FALSE(s.lights[0].two_sided);
  EXPECT_EQ(s.lights[1].center, Vec3(0, 0, 0));
  EXPECT_FLOAT_EQ(s.lights[1].radius, 1);
  EXPECT_EQ(s.lights[2].direction, Vec3(0, -1, 0));
  EXPECT_FLOAT_EQ(s.lights[2].angle_degrees, 0.5f);
  EXPECT_EQ(s.lights[3].map, "");
  EXPECT_FLOAT_EQ(s.lights[3].rotation_degrees, 0);
  EXPECT_EQ(s.lights[3].name, "light3");
}

TEST(GoodShot, CoatDefaults) {
  Shot s = parse(R"({"version": 1, "materials": {"c": {"type": "coated_diffuse"}}})");
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_FLOAT_EQ(s.materials[0].roughness.value, 0.2f);
  EXPECT_FLOAT_EQ(s.materials[0].ior, 1.5f);
}

TEST(GoodShot, FocusDistanceDefaultsToTheLookAtDistance) {
  Shot s = parse(R"({"version": 1, "camera": {"look_at": {"eye": [0, 3, 4], "target": [0, 0, 0]}}})");
  EXPECT_FLOAT_EQ(s.camera.focus_distance, 5);
  Shot m = parse(R"({"version": 1, "camera": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,9, 0,0,0,1]}})");
  EXPECT_FLOAT_EQ(m.camera.focus_distance, 5);
  expect_vec(m.camera.camera_to_world.point({0, 0, 0}), {0, 0, 9});
}

TEST(GoodShot, TransformAppliesScaleThenRotateThenTranslate) {
  Shot s = parse(R"({"version": 1, "materials": {"m": {}}, "objects": [
      {"mesh": "meshes/sphere.obj", "material": "m",
       "transform": {"translate": [0, 0, 1], "rotate": [90, 0, 0, 1], "scale": 2}}]})");
  const Transform& t = s.objects[0].object_to_world;
  expect_vec(t.point({1, 0, 0}), {0, 2, 1});
  expect_vec(t.inverse().point({0, 2, 1}), {1, 0, 0});
}

TEST(GoodShot, ListedRotationsApplyFirstToLast) {
  Shot s = parse(R"({"version": 1, "materials": {"m": {}}, "objects": [
      {"mesh": "meshes/sphere.obj", "material": "m", "transform": {"rotate": [[90, 0, 0, 1], [90, 1, 0, 0]]}}]})");
  // +x -> (about z) +y -> (about x) +z
  expect_vec(s.objects[0].object_to_world.vector({1, 0, 0}), {0, 0, 1});
}

TEST(GoodShot, NonUniformScaleAndMatrixAreRowMajor) {
  Shot s = parse(R"({"version": 1, "materials": {"m": {}}, "objects": [
      {"mesh": "meshes/sphere.obj", "material": "m", "transform": {"scale": [1, 2, 3]}},
      {"mesh": "meshes/sphere.obj", "material": "m",
       "transform": {"matrix": [0,-1,0,1, 1,0,0,2, 0,0,1,3, 0,0,0,1]}}]})");
  expect_vec(s.objects[0].object_to_world.point({1, 1, 1}), {1, 2, 3});
  expect_vec(s.objects[1].object_to_world.point({1, 0, 0}), {1, 3, 3});
  expect_vec(s.objects[1].object_to_world.inverse().point({1, 3, 3}), {1, 0, 0});
}

TEST(GoodShot, FramesAsOneNumberOrARange) {
  Shot one = parse(R"({"version": 1, "render": {"frames": 12}})");
  EXPECT_EQ(one.render.frame_start, 12);
  EXPECT_EQ(one.render.frame_end, 12);
  Shot range = parse(R"({"version": 1, "render": {"frames": [-2, 10]}})");
  EXPECT_EQ(range.render.frame_start, -2);
  EXPECT_EQ(range.render.frame_end, 10);
}

TEST(GoodShot, FilterWidthDefaultDependsOnType) {
  EXPECT_FLOAT_EQ(parse(R"({"version": 1, "render": {"filter": {"type": "box"}}})").render.filter_width, 1);
  EXPECT_FLOAT_EQ(parse(R"({"version": 1, "render": {"filter": {"type": "gaussian"}}})").render.filter_width, 3);
  Shot b = parse(R"({"version": 1, "render": {"filter": {"type": "box", "width": 2}}})");
  EXPECT_EQ(b.render.filter, PixelFilter::Box);
  EXPECT_FLOAT_EQ(b.render.filter_width, 2);
}

TEST(GoodShot, MaterialsKeepTheirFileOrder) {
  Shot s = parse(R"({"version": 1, "materials": {"zeta": {}, "alpha": {"albedo": 0.1}},
                      "objects": [{"mesh": "meshes/sphere.obj", "material": "alpha"}]})");
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "zeta");
  EXPECT_EQ(s.materials[1].name, "alpha");
  EXPECT_EQ(s.objects[0].material, 1);
}

TEST(GoodShot, IntegralNumbersAreIntegersAndBigSeedsFit) {
  Shot s = parse(R"({"version": 1.0, "render": {"spp": 16.0, "seed": 18446744073709551615}})");
  EXPECT_EQ(s.render.spp, 16);
  EXPECT_EQ(s.render.seed, 18446744073709551615ull);
}

TEST(GoodShot, SchemaKeyIsAllowedAtTheTop) {
  EXPECT_NO_THROW(parse(R"({"$schema": "../docs/shot.schema.json", "version": 1})"));
}

TEST(GoodShot, EveryTestSceneLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kScenes)) {
    if (e.path().extension() != ".json") continue;
    ++n;
    EXPECT_NO_THROW({
      try {
        load_shot(e.path().string());
      } catch (const Error& err) {
        ADD_FAILURE() << err.what();
        throw;
      }
    }) << e.path();
  }
  EXPECT_GE(n, 5);
}

TEST(GoodShot, FurnaceScenesAreWhatTheRenderTestsExpect) {
  for (const char* name : {"furnace.json", "furnace_grey.json"}) {
    Shot s = load_shot(kScenes + "/" + name);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Environment);
    EXPECT_EQ(s.lights[0].color * s.lights[0].intensity, Rgb(1));
    EXPECT_EQ(s.lights[0].map, "");
    ASSERT_EQ(s.objects.size(), 1u);
    EXPECT_EQ(s.objects[0].mesh, norm(kSphere));
  }
  EXPECT_EQ(load_shot(kScenes + "/furnace.json").materials[0].albedo.value, Rgb(1));
  EXPECT_EQ(load_shot(kScenes + "/furnace_grey.json").materials[0].albedo.value, Rgb(0.5f));
}

// ---- paths --------------------------------------------------------------------------

TEST(Paths, ResolveRelativeToTheShotFile) {
  test::TempDir dir;
  std::string map = dir.file("maps/sky.exr");
  std::string config = dir.file("ocio/config.ocio");
  std::string mesh = dir.file("geo/ball.obj");
  std::string shot = dir.file("shots/a.json", R"({"version": 1,
      "render": {"output": "../renders/a.####.exr"},
      "lights": [{"type": "environment", "map": "../maps/sky.exr"}],
      "materials": {"m": {}},
      "objects": [{"mesh": "../geo/ball.obj", "material": "m"},
                  {"mesh": ")" + kSphere + R"(", "material": "m"}],
      "color": {"config": "../ocio/config.ocio"}})");
  Shot s = load_shot(shot);
  EXPECT_EQ(s.render.output, norm(dir.path() + "/renders/a.####.exr"));
  EXPECT_EQ(s.lights[0].map, norm(map));
  EXPECT_EQ(s.objects[0].mesh, norm(mesh));
  EXPECT_EQ(s.objects[1].mesh, norm(kSphere));  // absolute paths stay as they are
  EXPECT_EQ(s.color.config, norm(config));
}

TEST(Paths, ShotInTheCurrentDirectoryKeepsRelativePaths) {
  test::TempDir dir;
  dir.file("ball.obj");
  auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  Shot s = parse_shot(R"({"version": 1, "materials": {"m": {}}, "objects": [{"mesh": "./ball.obj", "material": "m"}]})",
                      "shot.json");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(s.objects[0].mesh, "ball.obj");
  EXPECT_EQ(s.render.output, "out/frame.####.exr");
}

}  // namespace
}  // namespace dermis
