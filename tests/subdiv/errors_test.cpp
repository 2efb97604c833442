// Budget and bad cages: each case throws dermis::Error naming the object and the problem,
// never crashes (the ASan build runs these too).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "geometry/subdiv/osd_limit.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"
#include "tests/subdiv/test_cages.h"

namespace dermis {
namespace {

/// The message of the Error that `f` throws ("" if it throws nothing or something else).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (...) {
    return "<not a dermis::Error>";
  }
  return "";
}

void expect_error(const Cage& cage, const SubdivSettings& s, const std::vector<std::string>& words,
                  const TessellationOptions& o = {}) {
  std::string msg = error_of([&] { Tessellator t(cage, s, o); });
  ASSERT_FALSE(msg.empty()) << "no error for " << words[0];
  EXPECT_NE(msg.find("'" + cage.name + "'"), std::string::npos) << msg;
  for (const std::string& w : words) EXPECT_NE(msg.find(w), std::string::npos) << "missing \"" << w << "\" in: " << msg;
}

SubdivSettings level(int l, SubdivScheme scheme = SubdivScheme::catmull_clark) {
  SubdivSettings s;
  s.level = l;
  s.scheme = scheme;
  return s;
}

TEST(Budget, UniformLevelAboveTheBudgetFailsFastNamingLevelAndEstimate) {
  Cage cube = test::cube_cage();
  auto start = std::chrono::steady_clock::now();
  // 6 quads * 2 * 4^12 = 201326592 triangles: refused before any of them exists.
  expect_error(cube, level(12), {"level 12", "201326592", "50000000"});
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 0.5);
  EXPECT_EQ(Tessellator::estimate_triangles(cube, level(12)), 201326592u);
  // A smaller budget of the caller's choosing.
  TessellationOptions o;
  o.max_triangles = 1000;
  expect_error(cube, level(4), {"level 4", "3072", "1000"}, o);
  EXPECT_NO_THROW(Tessellator(cube, level(3), o));  // 768 triangles fit
}

TEST(Budget, AdaptiveDicingHasABudgetToo) {
  Cage torus = test::torus_cage(16, 12);
  SubdivSettings s;
  s.max_edge_pixels = 0.01f;
  s.max_level = 10;
  TessellationOptions o;
  o.edge_pixels = [](Vec3 a, Vec3 b) { return 1000 * length(a - b); };
  expect_error(torus, s, {"adaptive", "level 10", "triangles"}, o);
}

TEST(BadCages, IndexOutOfRange) {
  Cage c = test::cube_cage();
  c.face_vertex_indices[5] = 42;
  expect_error(c, level(1), {"face 1", "vertex 42", "8 vertices"});
}

TEST(BadCages, FaceWithFewerThanThreeVertices) {
  Cage c = test::cube_cage();
  c.face_vertex_counts = {4, 4, 4, 4, 4, 2, 2};
  expect_error(c, level(1), {"face 5", "2 vertices", "at least 3"});
}

TEST(BadCages, NonFinitePositions) {
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
    Cage c = test::cube_cage();
    c.positions[3].y = bad;
    expect_error(c, level(1), {"vertex 3", "non-finite"});
  }
}

TEST(BadCages, NonManifoldEdgesRepeatedVerticesAndFlippedFacesAreNotErrors) {
  // OpenSubdiv's Far::TopologyRefiner accepts all three (it tags them non-manifold and
  // makes them infinitely sharp); see nonmanifold_test.cpp for what they render as.
  Cage fin = test::cube_cage();  // a third quad on the cube's edge (4,5)
  fin.uvs.clear();
  fin.uv_indices.clear();
  fin.positions.push_back({-1, -2, 2});
  fin.positions.push_back({1, -2, 2});
  fin.face_vertex_counts.push_back(4);
  fin.face_vertex_indices.insert(fin.face_vertex_indices.end(), {4, 5, 9, 8});
  Cage flipped = test::cube_cage();
  std::reverse(flipped.face_vertex_indices.begin() + 4, flipped.face_vertex_indices.begin() + 8);
  Cage repeated = test::cube_cage();
  repeated.face_vertex_indices[2] = repeated.face_vertex_indices[0];
  for (const Cage* c : {&fin, &flipped, &repeated}) {
    std::string msg = error_of([&] { EXPECT_GT(Tessellator(*c, level(1)).triangle_count(), 40u); });
    EXPECT_EQ(msg, "");
  }
}

TEST(BadCages, LoopOnNonTriangles) {
  expect_error(test::cube_cage(), level(1, SubdivScheme::loop),
               {"face 0", "4 vertices", "loop scheme needs triangles"});
}

TEST(BadCages, TagsNamingMissingEdgesVerticesOrFaces) {
  Cage c = test::cube_cage();
  c.creases = {{0, 6, 2, 0}};  // a diagonal, not an edge
  expect_error(c, level(1), {"crease (0, 6)", "edge that does not exist"});
  c.creases = {{0, 99, 2, 0}};
  expect_error(c, level(1), {"crease (0, 99)", "vertex"});
  c.creases = {{0, 1, std::nanf(""), 0}};
  expect_error(c, level(1), {"crease (0, 1)", "sharpness"});
  c.creases.clear();
  c.corners = {{8, 1, 0}};
  expect_error(c, level(1), {"corner", "vertex 8"});
  c.corners = {{1, -2, 0}};
  expect_error(c, level(1), {"corner 1", "sharpness"});
  c.corners.clear();
  c.holes = {{6, 0}};
  expect_error(c, level(1), {"hole", "face 6", "6 faces"});
}

TEST(BadCages, UvIndicesOutOfRangeOrMissing) {
  Cage c = test::cube_cage();
  c.uv_indices[7] = 500;
  expect_error(c, level(1), {"face 1", "uv 500"});
  c.uv_indices.pop_back();
  expect_error(c, level(1), {"uv indices"});
}

TEST(BadCages, InconsistentSizes) {
  Cage c = test::cube_cage();
  c.face_vertex_indices.pop_back();
  expect_error(c, level(1), {"add up to 24", "23"});
  Cage empty;
  empty.name = "empty";
  expect_error(empty, level(1), {"no faces"});
}

TEST(BadSettings, RangesAndMissingProjection) {
  Cage c = test::cube_cage();
  expect_error(c, level(13), {"level 13", "outside"});
  expect_error(c, level(-1), {"level -1"});
  SubdivSettings s;
  s.max_edge_pixels = 0;
  TessellationOptions o;
  o.edge_pixels = [](Vec3, Vec3) { return 1.0f; };
  expect_error(c, s, {"max_edge_pixels", "positive"}, o);
  s.max_edge_pixels = 2;
  s.max_level = 20;
  expect_error(c, s, {"max_level 20"}, o);
  s.max_level = 4;
  expect_error(c, s, {"edge projection"});
  s.level = 2;
  expect_error(c, s, {"either"}, o);
}

TEST(BadPoses, WrongCountOrNonFinite) {
  Cage c = test::cube_cage();
  Tessellator t(c, level(1));
  std::vector<Vec3> pose = c.positions;
  pose.pop_back();
  std::string msg = error_of([&] { t.evaluate(pose); });
  EXPECT_NE(msg.find("'cube'"), std::string::npos);
  EXPECT_NE(msg.find("7 positions"), std::string::npos) << msg;
  pose = c.positions;
  pose[2].x = std::nanf("");
  msg = error_of([&] { t.evaluate(pose); });
  EXPECT_NE(msg.find("vertex 2"), std::string::npos) << msg;
}

TEST(OpenSubdivCallback, ItsMessagesAreReportedWithTheObjectName) {
  // Bypass our own checks to reach OpenSubdiv with a cage it refuses (Loop on quads): its
  // error callback's message comes back as a dermis::Error naming the object.
  Cage c = test::cube_cage();
  c.name = "osd_victim";
  LimitOptions o;
  o.scheme = SubdivScheme::loop;
  std::string msg = error_of([&] { LimitSurface s(c, o); });
  EXPECT_NE(msg.find("'osd_victim'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("OpenSubdiv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("non-triangular faces not supported by Loop"), std::string::npos) << msg;
  // The callback is process-wide and stays usable: a good cage still builds afterwards.
  o.scheme = SubdivScheme::catmull_clark;
  EXPECT_NO_THROW(LimitSurface(c, o));
}

}  // namespace
}  // namespace dermis
