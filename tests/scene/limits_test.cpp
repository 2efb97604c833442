// The limits of src/scene/limits.h: each value just inside a limit loads, just outside it
// is refused at its pointer with the limit and its reason, and inputs built to exhaust the
// loader (deep nesting, huge strings and files, a pipe as the shot) fail fast with one
// located error.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "src/scene/limits.h"
#include "tests/scene/shot_test_util.h"

namespace dermis {
namespace {

using test::errors_of;
using test::expect_error;
using test::parse;

std::string shot(const std::string& body) { return R"({"version": 1, )" + body + "}"; }
const std::string kObj = R"("materials": {"m": {}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m", )";
std::string sss(const std::string& keys) {
  return shot(R"("materials": {"m": {"type": "subsurface", )" + keys +
              R"(}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "m"}])");
}

// ---- the JSON text ------------------------------------------------------------------

TEST(JsonLimits, NestingPastTheLimitIsOneErrorAtTheBracket) {
  // 30000 nested arrays: refused at the 65th bracket, in time and memory linear in the text.
  std::string deep = R"({"version": 1, "render": )" + std::string(30000, '[') + std::string(30000, ']') + "}";
  auto t0 = std::chrono::steady_clock::now();
  std::vector<ErrorEntry> e = errors_of(deep);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(e.size(), 1u);
  // '{' is level 1 at column 1; the '[' at column 26 + 62 is level 64, the next one is 65.
  EXPECT_EQ(e[0].location, "1:" + std::to_string(25 + limits::kMaxJsonDepth));
  EXPECT_NE(e[0].message.find("nested deeper than 64 levels"), std::string::npos) << e[0].message;
  EXPECT_LT(seconds, 5.0);  // why: a generous bound on a linear scan, not a speed measurement
  // Objects count as well as arrays.
  std::string objs;
  for (int i = 0; i < 100; ++i) objs += R"({"a": )";
  EXPECT_NE(errors_of(objs + "1" + std::string(100, '}')).at(0).message.find("nested deeper"), std::string::npos);
}

TEST(JsonLimits, NestingAtTheLimitParses) {
  // 64 levels in all (the top-level object is one of them): the loader sees the document
  // and reports the schema error, not the limit.
  int inner = limits::kMaxJsonDepth - 2;
  std::string text = R"({"version": 1, "render": {"aovs": )" + std::string(size_t(inner), '[') +
                     std::string(size_t(inner), ']') + "}}";
  std::vector<ErrorEntry> e = errors_of(text);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].message.find("nested deeper"), std::string::npos) << e[0].format();
}

TEST(JsonLimits, BracketsInsideStringsDoNotCount) {
  std::string name(200, '[');
  Shot s = parse(shot(kObj + R"("name": ")" + name + R"("}])"));
  EXPECT_EQ(s.objects.at(0).name, name);
}

TEST(JsonLimits, LongStringsAreRefusedAtTheirStart) {
  std::string ok(limits::kMaxStringBytes, 'x');
  EXPECT_EQ(parse(shot(kObj + R"("name": ")" + ok + R"("}])")).objects.at(0).name, ok);
  std::string text = shot(kObj + "\n" + R"("name": ")" + std::string(10'000'000, 'x') + R"("}])");
  std::vector<ErrorEntry> e = errors_of(text);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].location, "2:9");
  EXPECT_NE(e[0].message.find("string longer than 4096 bytes"), std::string::npos) << e[0].message;
  // An escaped quote does not end the string.
  std::vector<ErrorEntry> esc =
      errors_of(shot(kObj + R"("name": ")" + std::string(3000, 'x') + "\\\"" + std::string(3000, 'y') + R"("}])"));
  ASSERT_EQ(esc.size(), 1u);
  EXPECT_NE(esc[0].message.find("string longer"), std::string::npos) << esc[0].message;
}

TEST(JsonLimits, HugeShotTextIsRefusedBeforeParsing) {
  std::string text = shot(R"("render": {"spp": 4})") + std::string(limits::kMaxShotBytes, ' ');
  std::vector<ErrorEntry> e = errors_of(text);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].location, "");
  EXPECT_NE(e[0].message.find("more than the 64 MiB a shot file may have"), std::string::npos) << e[0].message;
}

TEST(JsonLimits, ThousandsOfErrorsArePrintedAsAHundredAndACount) {
  std::string render = R"("render": {)";
  for (int i = 0; i < 1000; ++i) render += (i ? ", " : "") + std::string("\"bad") + std::to_string(i) + "\": 1";
  std::vector<ErrorEntry> e = errors_of(shot(render + "}"));
  ASSERT_EQ(e.size(), 101u);
  EXPECT_EQ(e[0].location, "/render/bad0");
  EXPECT_EQ(e[100].message, "and 900 more errors");
}

TEST(JsonLimits, ManyErrorsUnderALongPointerStayBoundedInMemory) {
  // 100 materials of 4000-byte names with 1000 unknown keys each: every error's pointer is
  // 4 KB, so holding the 100000 errors would take 400 MB; the loader keeps the first 1000.
  std::string name(4000, 'm');
  std::string keys;
  for (int i = 0; i < 1000; ++i) keys += (i ? ", \"" : "\"") + std::to_string(i) + "\": 0";
  std::string materials;
  for (int m = 0; m < 100; ++m) materials += (m ? ", \"" : "\"") + name + std::to_string(m) + "\": {" + keys + "}";
  std::vector<ErrorEntry> e = errors_of(shot(R"("materials": {)" + materials + "}"));
  ASSERT_EQ(e.size(), 101u);
  EXPECT_EQ(e[0].location, "/materials/" + name + "0/0");
  EXPECT_EQ(e[100].message, "and 99900 more errors");
  // Duplicate keys are capped the same way.
  std::string dups;
  for (int i = 0; i < 300; ++i) dups += R"("spp": 1, )";
  std::vector<ErrorEntry> d = errors_of(shot(R"("render": {)" + dups + R"("seed": 1})"));
  ASSERT_EQ(d.size(), 101u);
  EXPECT_EQ(d[1].location, "/render/spp");
}

TEST(JsonLimits, ObjectsOfMoreThan1024MembersAreRefusedBeforeParsing) {
  // The parser keeps members in file order with a linear search per insertion: an object
  // of 10^6 members would take 5 * 10^11 comparisons.
  std::string keys;
  for (int i = 0; i < 1025; ++i) keys += (i ? ", \"" : "\"") + std::to_string(i) + "\": 0";
  std::vector<ErrorEntry> e = errors_of("{\"version\": 1, \"render\": {" + keys + "}}");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].message.find("an object with more than 1024 members"), std::string::npos) << e[0].message;
  // Arrays may be long; commas in strings do not count.
  std::string list(5000, '1');
  for (size_t i = 1; i < list.size(); i += 2) list[i] = ',';
  EXPECT_EQ(errors_of(shot(R"("render": {"aovs": [)" + list + "]}")).at(0).message.find("members"), std::string::npos);
  EXPECT_NO_THROW(parse(shot(kObj + R"("name": ")" + std::string(2000, ',') + R"("}])")));
}

TEST(JsonLimits, ErrorsAreInFileOrderWithEscapedPointers) {
  std::vector<ErrorEntry> e = errors_of(
      shot(R"("materials": {"a/b": {"albedo": 2}, "c~d": {"albedo": 3}}, "render": {"spp": 0}, "camera": {"fov": 0})"));
  ASSERT_EQ(e.size(), 4u);
  EXPECT_EQ(e[0].location, "/materials/a~1b/albedo");
  EXPECT_EQ(e[1].location, "/materials/c~0d/albedo");
  EXPECT_EQ(e[2].location, "/render/spp");
  EXPECT_EQ(e[3].location, "/camera/fov");
}

TEST(ShotFile, APipeIsRefusedWithoutBlocking) {
  test::TempDir dir;
  std::string fifo = dir.path() + "/shot.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    load_shot(fifo);
    FAIL() << "loaded a FIFO";
  } catch (const Error& e) {
    EXPECT_EQ(e.entries().at(0).file, fifo);
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_NE(errors_of(shot(R"("color": {"config": "/dev/null"})")).at(0).message.find("is not a regular file"),
            std::string::npos);
}

// ---- numbers the renderer cannot represent --------------------------------------------

TEST(RepresentableValues, PositionsAndLengthsStayInsideTheTracedRange) {
  const std::string coord = "must be in [-1e+12, 1e+12] (the largest coordinate Dermis traces)";
  expect_error(shot(R"("camera": {"look_at": {"eye": [1e19, 0, 0], "target": [0, 0, 0]}})"), "/camera/look_at/eye/0",
               coord);
  expect_error(shot(R"("camera": {"look_at": {"eye": [0, 0, 5], "target": [0, -2e12, 0]}})"),
               "/camera/look_at/target/1", coord);
  expect_error(shot(R"("camera": {"aperture": 1e20})"), "/camera/aperture",
               "must be in [0, 1e+12] (the lengths Dermis represents), got 1e+20");
  expect_error(shot(R"("camera": {"focus_distance": 1e-20})"), "/camera/focus_distance",
               "must be in [1e-12, 1e+12] (the lengths Dermis represents)");
  expect_error(shot(R"("camera": {"matrix": [1,0,0,1e30, 0,1,0,0, 0,0,1,5, 0,0,0,1]})"), "/camera/matrix/3",
               "translation must be in [-1e+12, 1e+12]");
  expect_error(shot(R"("lights": [{"type": "quad", "corner": [1e30, 0, 0]}])"), "/lights/0/corner/0", coord);
  expect_error(shot(R"("lights": [{"type": "sphere", "center": [0, 1e13, 0]}])"), "/lights/0/center/1", coord);
  expect_error(shot(R"("lights": [{"type": "sphere", "radius": 1e-30}])"), "/lights/0/radius",
               "must be in [1e-12, 1e+12]");
  expect_error(shot(R"("lights": [{"type": "sphere", "radius": 1e30}])"), "/lights/0/radius",
               "must be in [1e-12, 1e+12]");
  expect_error(shot(kObj + R"("transform": {"translate": [0, 0, 1e30]}}])"), "/objects/0/transform/translate/2", coord);
  // Just inside every limit loads.
  Shot s = parse(shot(R"("camera": {"look_at": {"eye": [1e12, 0, 0], "target": [-1e12, 0, 0]}, "aperture": 1e12,
                                    "focus_distance": 1e-12},
                         "lights": [{"type": "sphere", "center": [0, 1e12, 0], "radius": 1e-12}])"));
  EXPECT_FLOAT_EQ(s.camera.aperture_radius, 1e12f);
  EXPECT_FLOAT_EQ(s.lights.at(0).radius, 1e-12f);
}

TEST(RepresentableValues, QuadLightsBlameTheRealCause) {
  // Long edges: their float cross product overflows, which used to read as "parallel".
  std::vector<ErrorEntry> e =
      errors_of(shot(R"("lights": [{"type": "quad", "edge_u": [1e20, 0, 0], "edge_v": [0, 0, 1e20]}])"));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].location, "/lights/0/edge_u");
  EXPECT_NE(e[0].message.find("edge_u has length 1e+20, which must be in [1e-12, 1e+12]"), std::string::npos);
  EXPECT_EQ(e[1].location, "/lights/0/edge_v");
  // Short edges: the float cross product underflows.
  expect_error(shot(R"("lights": [{"type": "quad", "edge_u": [1e-20, 0, 0], "edge_v": [0, 0, 1]}])"),
               "/lights/0/edge_u", "edge_u has length 1e-20");
  // Each edge is a length but the area is not.
  expect_error(shot(R"("lights": [{"type": "quad", "edge_u": [1e-12, 0, 0], "edge_v": [1e-12, 0, 1e-15]}])"),
               "/lights/0", "the quad's area 1e-27 is below 1e-24");
  // Really parallel edges are still called parallel, whatever their size.
  expect_error(shot(R"("lights": [{"type": "quad", "edge_u": [1e11, 0, 0], "edge_v": [-1e11, 0, 0]}])"), "/lights/0",
               "edge_u and edge_v are parallel");
  Shot s = parse(shot(R"("lights": [{"type": "quad", "edge_u": [1e11, 0, 0], "edge_v": [0, 0, 1e-6]}])"));
  EXPECT_FLOAT_EQ(s.lights.at(0).edge_u.x, 1e11f);
}

TEST(RepresentableValues, TinyDirectionsAreStillDirections) {
  Shot s = parse(shot(R"("lights": [{"type": "distant", "direction": [1e-30, 0, 0]}])"));
  EXPECT_FLOAT_EQ(s.lights.at(0).direction.x, 1.0f);
  Shot r = parse(shot(kObj + R"("transform": {"rotate": [90, 0, 1e-30, 0]}}])"));
  Vec3 x = r.objects.at(0).object_to_world.vector({1, 0, 0});
  EXPECT_NEAR(x.z, -1.0f, 1e-6f);
  // Large quaternion components: their float norm would overflow to a zero rotation.
  Shot q = parse(shot(kObj + R"("transform": {"quaternion": [1e20, 1e20, 0, 0]}}])"));
  Vec3 y = q.objects.at(0).object_to_world.vector({0, 1, 0});
  EXPECT_NEAR(y.z, 1.0f, 1e-6f);  // 90 degrees about x
}

TEST(RepresentableValues, RadianceMustStayFinite) {
  expect_error(shot(R"("lights": [{"type": "quad", "color": [1e30, 1, 1], "intensity": 1e30}])"), "/lights/0/intensity",
               "radiance (color x intensity x 2^exposure) peaks at 1e+60, above 1e+20");
  expect_error(shot(R"("lights": [{"type": "distant", "intensity": 3e38, "exposure": 64}])"), "/lights/0/intensity",
               "irradiance");
  expect_error(shot(R"("lights": [{"type": "sphere", "exposure": 64, "color": [1e10, 0, 0]}])"), "/lights/0/exposure",
               "peaks at 1.8");
  EXPECT_NO_THROW(parse(shot(R"("lights": [{"type": "quad", "intensity": 1e20}])")));
}

TEST(RepresentableValues, SubsurfaceScatterDistances) {
  // The product radius x scale is the profile's distance: it may fail where neither does.
  expect_error(sss(R"("scale": 1e-25)"), "/materials/m/scale",
               "radius x scale is 1e-25 in channel R, outside [1e-12, 1e+12]");
  expect_error(sss(R"("radius": [1, 1, 1e-13])"), "/materials/m/radius", "in channel B");
  expect_error(sss(R"("radius": 1e6, "scale": 1e7)"), "/materials/m/scale", "radius x scale is 1e+13 in channel R");
  expect_error(sss(R"("profile": [{"type": "gaussian", "radius": 1e-30}])"), "/materials/m/profile/0/radius",
               "the lobe's radius x scale is 1e-30");
  expect_error(sss(R"("profile": [{"type": "gaussian", "radius": 1, "weight": [1, 0, 1]}])"), "/materials/m/profile",
               "no lobe has a positive weight in channel G");
  // A channel without albedo needs no lobe.
  EXPECT_NO_THROW(
      parse(sss(R"("albedo": [0.5, 0, 0.5], "profile": [{"type": "cubic", "radius": 1, "weight": [1, 0, 1]}])")));
  EXPECT_NO_THROW(parse(sss(R"("radius": 1e-6, "scale": 1e-6)")));
  expect_error(sss(R"("diffuse_depth": 2147483647)"), "/materials/m/diffuse_depth", "must be in [0, 1024]");
}

TEST(RepresentableValues, FramesStayWhereFloatTimesResolveTheShutter) {
  expect_error(shot(R"("render": {"frames": 2147483647})"), "/render/frames",
               "must be in [-100000, 100000] (frame times are single-precision");
  std::vector<ErrorEntry> e = errors_of(shot(R"("render": {"frames": [-2147483648, 2147483647]})"));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].location, "/render/frames/0");
  EXPECT_EQ(e[1].location, "/render/frames/1");
  EXPECT_NE(e[1].message.find("must be in [-100000, 100000]"), std::string::npos);
  expect_error(shot(kObj + R"("animation": {"keys": [{"frame": -3e38}, {"frame": 1}]}}])"),
               "/objects/0/animation/keys/0/frame", "must be in [-100000, 100000]");
  EXPECT_EQ(parse(shot(R"("render": {"frames": [-100000, 100000]})")).render.frame_end, 100000);
}

TEST(RepresentableValues, TransformScalesAndAngles) {
  expect_error(shot(kObj + R"("transform": {"scale": 1e-30}}])"), "/objects/0/transform/scale",
               "|scale| must be in [1e-12, 1e+12]");
  expect_error(shot(kObj + R"("transform": {"scale": [1, 1e20, 1]}}])"), "/objects/0/transform/scale/1", "got 1e+20");
  expect_error(shot(kObj + R"("transform": {"matrix": [1e30,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}}])"),
               "/objects/0/transform/matrix", "column 0 of the 3x3 part has length 1e+30");
  expect_error(shot(kObj + R"("transform": {"rotate": [1e30, 0, 1, 0]}}])"), "/objects/0/transform/rotate/0",
               "angle must be in [-100000, 100000]");
  expect_error(shot(kObj + R"("transform": {"euler": [0, 1e30, 0]}}])"), "/objects/0/transform/euler/1",
               "must be in [-100000, 100000]");
  expect_error(shot(R"("lights": [{"type": "environment", "rotation": 1e30}])"), "/lights/0/rotation",
               "must be in [-100000, 100000]");
  EXPECT_NO_THROW(parse(shot(kObj + R"("transform": {"scale": -1e-12, "rotate": [-1e5, 1, 0, 0]}}])")));
}

TEST(RepresentableValues, CameraKeysAreRigid) {
  // A scaled camera would write EXR camera matrices that disagree with its pixels.
  expect_error(shot(R"("camera": {"animation": {"keys": [{"frame": 1, "translate": [0, 0, 5], "scale": 2}]}})"),
               "/camera/animation/keys/0/scale", "a camera is rigid");
  expect_error(
      shot(R"("camera": {"animation": {"keys": [{"frame": 1, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,5, 0,0,0,1]}]}})"),
      "/camera/animation/keys/0/matrix", "a camera key must be a rotation plus a translation (no scale)");
  expect_error(shot(R"("camera": {"animation": {"keys": [{"frame": 1, "translate": [0, 0, 1e30]}]}})"),
               "/camera/animation/keys/0/translate/2", "the largest coordinate Dermis traces");
}

TEST(RepresentableValues, DepthsFovAndCheckers) {
  expect_error(shot(R"("render": {"max_depth": 2147483647})"), "/render/max_depth", "must be in [1, 1024]");
  expect_error(shot(R"("camera": {"fov": 1e-30})"), "/camera/fov",
               "must be in [0.001, 180) (narrower views lose their pixel directions)");
  expect_error(shot(R"("materials": {"m": {"albedo": {"checker": {"scale": 3e38}}}})"),
               "/materials/m/albedo/checker/scale", "must be in (0, 1e+06]");
}

}  // namespace
}  // namespace dermis
