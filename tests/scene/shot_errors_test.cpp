// Every error path of the shot loader: the file and the JSON pointer (or line:col) of each
// problem, a message that says what is wrong, and all of a file's problems at once.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/scene/bad_manifest.h"
#include "tests/scene/shot_test_util.h"

namespace dermis {
namespace {

using test::errors_of;
using test::expect_error;
using test::kScenes;
using test::kSphere;

/// `body` inside a version-1 shot with one material "m" and the sphere mesh available.
std::string shot(const std::string& body) { return R"({"version": 1, )" + body + "}"; }

// ---- the file itself ----------------------------------------------------------------

TEST(ShotErrors, MissingFileIsOneClearError) {
  try {
    load_shot("no/such/shot.json");
    FAIL() << "loaded a missing file";
  } catch (const Error& e) {
    ASSERT_EQ(e.entries().size(), 1u);
    EXPECT_EQ(e.entries()[0].file, "no/such/shot.json");
    EXPECT_EQ(e.entries()[0].location, "");
    EXPECT_EQ(e.entries()[0].format(), "no/such/shot.json: cannot open shot file: no such file");
  }
}

TEST(ShotErrors, DirectoryIsNotAShot) {
  try {
    load_shot(kScenes);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(ShotErrors, MalformedJsonGivesLineAndColumn) {
  std::vector<ErrorEntry> e = errors_of("{\n  \"version\": 1,\n  \"render\": {\"spp\": 4 \"fov\": 1}\n}", "shot.json");
  ASSERT_EQ(e.size(), 1u);
  // The end of the offending token (the closing '"' of "fov"), as nlohmann counts.
  EXPECT_EQ(e[0].location, "3:27");
  EXPECT_NE(e[0].message.find("syntax error while parsing object - unexpected string literal"), std::string::npos)
      << e[0].message;
  EXPECT_EQ(e[0].message.find("json.exception"), std::string::npos) << "library prefix leaked: " << e[0].message;
  EXPECT_EQ(e[0].format().rfind("shot.json:3:27: syntax error", 0), 0u) << e[0].format();
}

TEST(ShotErrors, MalformedJsonPositionsAtLineStartAndEnd) {
  EXPECT_EQ(errors_of("{\n").at(0).location, "2:1");  // unexpected end of input
  EXPECT_EQ(errors_of("").at(0).location, "1:1");
  EXPECT_EQ(errors_of("{\"version\": 1,}").at(0).location, "1:15");  // trailing comma
  EXPECT_EQ(errors_of("{\"a\":\n\n   tru}").at(0).location, "3:7");
}

TEST(ShotErrors, NumberTooLargeForADoubleIsLocated) {
  std::vector<ErrorEntry> e = errors_of("{\"version\": 1,\n \"render\": {\"fps\": 1e400}}");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].location, "2:20");
  EXPECT_EQ(e[0].message, "number overflow parsing '1e400'");
}

TEST(ShotErrors, TopLevelMustBeAnObject) {
  std::vector<ErrorEntry> e = errors_of("[1, 2]");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].location, "");
  EXPECT_NE(e[0].message.find("must be a JSON object"), std::string::npos);
}

TEST(ShotErrors, VersionIsRequiredAndMustBeOne) {
  expect_error(R"({"render": {}})", "", "missing required key \"version\"");
  // A newer version reports only that: the rest would be noise.
  expect_error(R"({"version": 2, "render": {"spp": 0, "bogus": 1}})", "/version", "unsupported version 2");
  expect_error(R"({"version": "1"})", "/version", "expected an integer, got string \"1\"");
}

// ---- keys ---------------------------------------------------------------------------

TEST(ShotErrors, UnknownKeySuggestsTheNearestValidKey) {
  expect_error(shot(R"("render": {"sppp": 4})"), "/render/sppp", "unknown key \"sppp\" (did you mean \"spp\"?)");
  expect_error(shot(R"("objetcs": [])"), "/objetcs", "did you mean \"objects\"?");
  expect_error(shot(R"("camera": {"aperature": 0.1})"), "/camera/aperature", "did you mean \"aperture\"?");
  expect_error(shot(R"("camera": {"focal_distance": 3})"), "/camera/focal_distance",
               "did you mean \"focus_distance\"?");
  expect_error(shot(R"("colour": {})"), "/colour", "did you mean \"color\"?");
  expect_error(shot(R"("render": {"Resolution": [1, 1]})"), "/render/Resolution", "did you mean \"resolution\"?");
}

TEST(ShotErrors, UnknownKeyWithoutANearMissListsTheValidKeys) {
  expect_error(shot(R"("render": {"threads": 4})"), "/render/threads",
               "unknown key \"threads\" (valid: resolution, spp, max_depth, rr_depth, seed, filter, output, aovs, "
               "frames, fps, max_triangles, ");
  // Every key of the block is listed, whatever keys later features add.
  expect_error(shot(R"("render": {"threads": 4})"), "/render/threads", "noise_threshold, min_spp, texture_cache_mb, light_sampler)");
}

TEST(ShotErrors, KeyOfAnotherLightTypeSaysWhatThisTypeTakes) {
  expect_error(shot(R"("lights": [{"type": "quad", "radius": 1}])"), "/lights/0/radius",
               "key \"radius\" is not valid for a quad light (a quad light takes corner, edge_u, edge_v, two_sided)");
  expect_error(shot(R"("lights": [{"type": "sphere", "radiuss": 1}])"), "/lights/0/radiuss",
               "did you mean \"radius\"?");
}

TEST(ShotErrors, CoatKeysOnAPlainDiffuse) {
  expect_error(shot(R"("materials": {"m": {"ior": 1.5}})"), "/materials/m/ior",
               "only a coated_diffuse material has a coat");
}

TEST(ShotErrors, DuplicateKeysAreReportedAtTheirPointer) {
  expect_error(shot(R"("camera": {"fov": 30, "fov": 40})"), "/camera/fov", "duplicate key \"fov\"");
  // Pointer tracking through arrays and nested objects.
  expect_error(shot(R"("lights": [{"type": "quad"}, {"type": "sphere", "center": [0, 1, 0], "name": "a",
                                   "name": "b"}])"),
               "/lights/1/name", "duplicate key \"name\"");
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m"},
                      {"mesh": "meshes/sphere.obj", "material": "m",
                       "transform": {"rotate": [[90, 0, 1, 0], [45, 1, 0, 0]], "scale": 1, "scale": 2}}])"),
               "/objects/1/transform/scale", "duplicate key \"scale\"");
}

TEST(ShotErrors, MissingRequiredKeys) {
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"material": "m"}])"), "/objects/0",
               "missing required key \"mesh\"");
  expect_error(shot(R"("objects": [{"mesh": "meshes/sphere.obj"}])"), "/objects/0",
               "missing required key \"material\"");
  expect_error(shot(R"("lights": [{"intensity": 2}])"), "/lights/0", "missing required key \"type\"");
  expect_error(shot(R"("camera": {"look_at": {"eye": [1, 2, 3]}})"), "/camera/look_at",
               "missing required key \"target\"");
}

// ---- types --------------------------------------------------------------------------

TEST(ShotErrors, WrongTypesNameWhatWasExpectedAndFound) {
  expect_error(shot(R"("render": {"spp": "16"})"), "/render/spp", "expected an integer, got string \"16\"");
  expect_error(shot(R"("render": {"spp": 1.5})"), "/render/spp", "expected an integer, got 1.5");
  expect_error(shot(R"("render": {"resolution": [64]})"), "/render/resolution",
               "expected [width, height], got an array of 1 element");
  expect_error(shot(R"("render": {"fps": true})"), "/render/fps", "expected a number, got true");
  expect_error(shot(R"("render": {"output": 3})"), "/render/output", "expected a string, got 3");
  expect_error(shot(R"("render": [])"), "/render", "expected an object, got an array of 0 elements");
  expect_error(shot(R"("lights": [{"type": "quad", "two_sided": "yes"}])"), "/lights/0/two_sided",
               "expected true or false, got string \"yes\"");
  expect_error(shot(R"("lights": [{"type": "sphere", "center": [0, "1", 0]}])"), "/lights/0/center/1",
               "expected a number, got string \"1\"");
  expect_error(shot(R"("lights": {})"), "/lights", "expected an array, got an object");
  expect_error(shot(R"("materials": [])"), "/materials", "expected an object mapping material names to materials");
  expect_error(shot(R"("materials": {"m": {"albedo": [1, 1]}})"), "/materials/m/albedo",
               "expected a colour [r, g, b] or a number");
  expect_error(shot(R"("camera": {"shutter": 0.5})"), "/camera/shutter", "expected an array of 2 numbers");
  expect_error(shot(R"("render": {"frames": "1-10"})"), "/render/frames", "expected a frame number or [start, end]");
  expect_error(shot(R"("render": {"spp": null})"), "/render/spp", "expected an integer, got null");
}

TEST(ShotErrors, UnknownEnumValuesListTheValidOnes) {
  expect_error(shot(R"("render": {"filter": {"type": "gausian"}})"), "/render/filter/type",
               "unknown filter type \"gausian\" (valid: blackman-harris, gaussian, box); did you mean \"gaussian\"?");
  expect_error(shot(R"("lights": [{"type": "point"}])"), "/lights/0/type",
               "unknown light type \"point\" (valid: quad, sphere, distant, environment)");
  expect_error(shot(R"("camera": {"type": "orthographic"})"), "/camera/type", "unknown camera type \"orthographic\"");
  expect_error(shot(R"("materials": {"m": {"type": "glass"}})"), "/materials/m/type",
               "unknown material type \"glass\"");
  expect_error(shot(R"("render": {"aovs": ["albedo", "normal"]})"), "/render/aovs/1", "unknown AOV \"normal\"");
}

// ---- ranges -------------------------------------------------------------------------

struct RangeCase {
  const char* body;
  const char* pointer;
  const char* message;
};

TEST(ShotErrors, OutOfRangeValues) {
  const RangeCase cases[] = {
      {R"("render": {"spp": 0})", "/render/spp", "must be >= 1, got 0"},
      {R"("render": {"resolution": [0, 64]})", "/render/resolution/0", "must be in [1, 65536], got 0"},
      {R"("render": {"resolution": [64, 100000]})", "/render/resolution/1", "must be in [1, 65536], got 100000"},
      {R"("render": {"max_depth": 0})", "/render/max_depth", "must be in [1, 1024]"},
      {R"("render": {"rr_depth": -1})", "/render/rr_depth", "must be in [0, 1024]"},
      {R"("render": {"seed": -1})", "/render/seed", "must be >= 0"},
      {R"("render": {"fps": 0})", "/render/fps", "must be > 0"},
      {R"("render": {"filter": {"width": 0}})", "/render/filter/width", "must be in (0, 16]"},
      {R"("render": {"spp": 3000000000})", "/render/spp", "integer 3000000000 is too large"},
      {R"("render": {"frames": [5, 3]})", "/render/frames", "end frame 3 is before start frame 5"},
      {R"("camera": {"fov": 0})", "/camera/fov", "must be in (0, 180), got 0"},
      {R"("camera": {"fov": 180})", "/camera/fov", "must be in (0, 180), got 180"},
      {R"("camera": {"aperture": -0.1})", "/camera/aperture", "must be >= 0"},
      {R"("camera": {"focus_distance": 0})", "/camera/focus_distance", "must be > 0"},
      {R"("camera": {"shutter": [0.5, 0]})", "/camera/shutter", "shutter closes before it opens"},
      {R"("camera": {"shutter": [-2, 0]})", "/camera/shutter/0", "must be in [-1, 1]"},
      {R"("lights": [{"type": "quad", "intensity": -1}])", "/lights/0/intensity", "must be >= 0, got -1"},
      {R"("lights": [{"type": "quad", "color": [1, -0.5, 1]}])", "/lights/0/color/1", "must be >= 0"},
      {R"("lights": [{"type": "sphere", "radius": 0}])", "/lights/0/radius", "must be > 0"},
      {R"("lights": [{"type": "distant", "angle": 180}])", "/lights/0/angle", "must be in [0, 180)"},
      {R"("lights": [{"type": "distant", "direction": [0, 0, 0]}])", "/lights/0/direction", "has zero length"},
      {R"("lights": [{"type": "quad", "exposure": 100}])", "/lights/0/exposure", "must be in [-64, 64]"},
      {R"("materials": {"m": {"albedo": [0.5, 1.2, 0.5]}})", "/materials/m/albedo/1", "must be in [0, 1], got 1.2"},
      {R"("materials": {"m": {"albedo": -0.1}})", "/materials/m/albedo", "must be in [0, 1], got -0.1"},
      {R"("materials": {"m": {"type": "coated_diffuse", "roughness": 1.5}})", "/materials/m/roughness",
       "must be in [0, 1]"},
      {R"("materials": {"m": {"type": "coated_diffuse", "ior": 1}})", "/materials/m/ior", "must be > 1, got 1"},
      {R"("render": {"fps": 1e39})", "/render/fps", "too large"},
  };
  for (const RangeCase& c : cases) {
    SCOPED_TRACE(c.body);
    expect_error(shot(c.body), c.pointer, c.message);
  }
}

// ---- geometry -----------------------------------------------------------------------

TEST(ShotErrors, DegenerateQuadLights) {
  expect_error(shot(R"("lights": [{"type": "quad", "edge_v": [0, 0, 0]}])"), "/lights/0/edge_v",
               "edge_v has zero length");
  expect_error(shot(R"("lights": [{"type": "quad", "edge_u": [1, 0, 0], "edge_v": [-2, 0, 0]}])"), "/lights/0",
               "edge_u and edge_v are parallel: the quad has no area");
}

TEST(ShotErrors, NonInvertibleTransforms) {
  std::string obj = R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m", )";
  expect_error(shot(obj + R"("transform": {"matrix": [1,0,0,0, 0,0,0,0, 0,0,1,0, 0,0,0,1]}}])"),
               "/objects/0/transform/matrix", "matrix is not invertible");
  expect_error(shot(obj + R"("transform": {"scale": [1, 0, 1]}}])"), "/objects/0/transform/scale",
               "scale must not be zero");
  expect_error(shot(obj + R"("transform": {"scale": 0}}])"), "/objects/0/transform/scale", "scale must not be zero");
  expect_error(shot(obj + R"("transform": {"rotate": [30, 0, 0, 0]}}])"), "/objects/0/transform/rotate",
               "rotation axis must not be zero");
  expect_error(shot(obj + R"("transform": {"rotate": [[30, 0, 1, 0], [30, 0, 0, 0]]}}])"),
               "/objects/0/transform/rotate/1", "rotation axis must not be zero");
  expect_error(shot(obj + R"("transform": {"rotate": [[30, 0, 1]]}}])"), "/objects/0/transform/rotate/0",
               "expected an array of 4 numbers");
  expect_error(shot(obj + R"("transform": {"matrix": [1, 0, 0]}}])"), "/objects/0/transform/matrix",
               "expected an array of 16 numbers");
}

TEST(ShotErrors, TransposedMatrixIsExplained) {
  expect_error(shot(R"("camera": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,5,1]})"), "/camera/matrix",
               "the last row must be [0, 0, 0, 1], got [0, 1, 5, 1]; matrices are row-major with the translation in "
               "elements 3, 7, 11 (is it transposed?)");
}

TEST(ShotErrors, CameraMatrixMustBeRigid) {
  for (const char* m : {"[2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,1]", "[1,0.5,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]",
                        "[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]"}) {
    SCOPED_TRACE(m);
    expect_error(shot(std::string(R"("camera": {"matrix": )") + m + "}"), "/camera/matrix",
                 "must be a rotation plus a translation");
  }
}

TEST(ShotErrors, DegenerateLookAt) {
  expect_error(shot(R"("camera": {"look_at": {"eye": [1, 1, 1], "target": [1, 1, 1]}})"), "/camera/look_at",
               "eye and target are the same point");
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 5, 0], "target": [0, 0, 0]}})"), "/camera/look_at/up",
               "up is parallel to the view direction");
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 5, 0], "target": [0, 0, 0], "up": [0, 0, 0]}})"),
               "/camera/look_at/up", "up has zero length");
  // Far from the origin the float square of the distance overflows; in double it does not,
  // so the real cause is named (the eye is beyond the coordinate limit), not "parallel".
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 0, 1e30], "target": [0, 0, 0]}})"), "/camera/look_at/eye/2",
               "must be in [-1e+12, 1e+12] (the largest coordinate Dermis traces)");
  // Close but distinct points are not "the same point".
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 0, 1e-30], "target": [0, 0, 0]}})"), "/camera/look_at",
               "eye and target are 1e-30 apart, closer than the smallest length");
  // A tiny but non-zero up is a direction.
  EXPECT_NO_THROW(
      test::parse(shot(R"("camera": {"look_at": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1e-30, 0]}})")));
}

TEST(ShotErrors, EitherOrKeys) {
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 0, 1], "target": [0, 0, 0]},
                                  "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})"),
               "/camera", "give either \"look_at\" or \"matrix\", not both");
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m",
                        "transform": {"scale": 2, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}}])"),
               "/objects/0/transform", "give either \"matrix\" or translate/rotate/scale, not both");
}

// ---- references and files -----------------------------------------------------------

TEST(ShotErrors, DanglingMaterialInTheDocumentedStyle) {
  std::string text = R"({"version": 1, "materials": {"skin": {}, "floor": {}}, "objects": [
      {"mesh": ")" + kSphere +
                     R"(", "material": "skin"}, {"mesh": ")" + kSphere + R"(", "material": "floor"},
      {"mesh": ")" + kSphere +
                     R"(", "material": "skn"}]})";
  std::vector<ErrorEntry> e = errors_of(text, "shot.json");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].format(), "shot.json: /objects/2/material: unknown material \"skn\" (have: skin, floor)");
  expect_error(shot(R"("objects": [{"mesh": "meshes/sphere.obj", "material": "m"}])"), "/objects/0/material",
               "unknown material \"m\" (no materials are defined)");
}

TEST(ShotErrors, BrokenMaterialIsNotAlsoADanglingReference) {
  expect_error(
      shot(R"("materials": {"m": {"albedo": 2}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m"}])"),
      "/materials/m/albedo", "must be in [0, 1]");
}

TEST(ShotErrors, MissingReferencedFiles) {
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/spher.obj", "material": "m"}])"),
               "/objects/0/mesh",
               "mesh file not found: \"meshes/spher.obj\" (resolved to \"" + kScenes + "/meshes/spher.obj\")");
  expect_error(shot(R"("lights": [{"type": "environment", "map": "sky.exr"}])"), "/lights/0/map",
               "environment map not found: \"sky.exr\"");
  expect_error(shot(R"("color": {"config": "none.ocio"})"), "/color/config", "OCIO config not found");
  expect_error(shot(R"("lights": [{"type": "environment", "map": "meshes"}])"), "/lights/0/map",
               "is not a regular file");
}

TEST(ShotErrors, MeshMustBeObjAndOutputMustBeExr) {
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/sphere.abc", "material": "m"}])"),
               "/objects/0/mesh", "mesh must be a Wavefront OBJ file ending in \".obj\"");
  expect_error(shot(R"("render": {"output": "out/beauty.####.png"})"), "/render/output",
               "output must be an OpenEXR path ending in \".exr\"");
  expect_error(shot(R"("render": {"output": ""})"), "/render/output", "must not be empty");
}

TEST(ShotErrors, DuplicateNamesAndEnvironments) {
  expect_error(shot(R"("lights": [{"type": "quad", "name": "key"}, {"type": "sphere", "name": "key"}])"),
               "/lights/1/name", "duplicate light name \"key\" (also /lights/0)");
  expect_error(shot(R"("materials": {"m": {}}, "objects": [{"name": "a", "mesh": "meshes/sphere.obj", "material": "m"},
                       {"name": "a", "mesh": "meshes/plane.obj", "material": "m"}])"),
               "/objects/1/name", "duplicate object name \"a\" (also /objects/0)");
  expect_error(shot(R"("lights": [{"type": "environment"}, {"type": "environment"}])"), "/lights/1",
               "only one environment light is allowed (another is /lights/0)");
  expect_error(shot(R"("render": {"aovs": ["Z", "Z"]})"), "/render/aovs/1", "AOV \"Z\" is listed twice");
}

TEST(ShotErrors, PointerTokensAreEscaped) {
  expect_error(shot(R"("materials": {"a/b~c": {"albedo": 3}})"), "/materials/a~1b~0c/albedo", "must be in [0, 1]");
}

// ---- all at once --------------------------------------------------------------------

TEST(ShotErrors, AllErrorsOfAFileAreReportedTogether) {
  std::string text = R"({"version": 1,
    "render": {"spp": 0, "resolution": [0, -1], "fitler": {}},
    "camera": {"fov": 200},
    "lights": [{"type": "quad", "edge_u": [0, 0, 0], "intensity": -2}],
    "materials": {"skin": {"albedo": [2, 0, 0]}},
    "objects": [{"mesh": "meshes/nope.obj", "material": "skn"}],
    "colour": {}})";
  std::vector<ErrorEntry> e = errors_of(text, "shot.json");
  std::vector<std::string> pointers;
  for (const ErrorEntry& x : e) {
    EXPECT_EQ(x.file, "shot.json");
    pointers.push_back(x.location);
  }
  // In the order they appear in the file.
  EXPECT_EQ(pointers, (std::vector<std::string>{"/render/spp", "/render/resolution/0", "/render/resolution/1",
                                                "/render/fitler", "/camera/fov", "/lights/0/edge_u",
                                                "/lights/0/intensity", "/materials/skin/albedo/0", "/objects/0/mesh",
                                                "/objects/0/material", "/colour"}));
  try {
    parse_shot(text, "shot.json");
  } catch (const Error& err) {
    std::string what = err.what();
    EXPECT_EQ(size_t(std::count(what.begin(), what.end(), '\n')), e.size() - 1);
    EXPECT_NE(what.find("shot.json: /camera/fov: must be in (0, 180), got 200"), std::string::npos) << what;
  }
}

// ---- the bad shots the CLI tests run ------------------------------------------------

/// tests/scenes/bad/EXPECTED.tsv (tests/scene/bad_manifest.h): the loader reports exactly
/// the load-stage lines of each file, in order, and accepts the files whose lines are all
/// found later by `dermis render` (bad_input_test checks those).
TEST(BadShots, EachGivesExactlyTheErrorsOfTheManifest) {
  const std::string dir = kScenes + "/bad";
  std::map<std::string, std::vector<test::BadRow>> manifest;
  for (test::BadRow& r : test::read_bad_manifest(dir)) manifest[r.file].push_back(r);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    ASSERT_TRUE(manifest.count(name)) << name << " is not listed in EXPECTED.tsv";
    std::vector<test::BadRow> want;
    for (const test::BadRow& r : manifest[name])
      if (!r.render) want.push_back(r);
    std::string path = entry.path().string();
    try {
      load_shot(path);
      EXPECT_TRUE(want.empty()) << name << " loaded without error";
    } catch (const Error& e) {
      ASSERT_EQ(e.entries().size(), want.size()) << e.what();
      for (size_t i = 0; i < want.size(); ++i)
        EXPECT_TRUE(test::matches(e.entries()[i].format(), want[i], path, dir))
            << e.entries()[i].format() << "\nwanted (EXPECTED.tsv:" << want[i].line
            << "): " << test::expected_prefix(want[i], path, dir) << "..." << want[i].message;
    }
    manifest.erase(name);
  }
  EXPECT_GE(files, 60);
  for (const auto& [name, _] : manifest) ADD_FAILURE() << "EXPECTED.tsv lists " << name << ", which does not exist";
}

}  // namespace
}  // namespace dermis
