#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/mesh.h"
#include "src/core/error.h"

namespace dermis {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  auto dir = std::filesystem::temp_directory_path() / "dermis_obj_test";
  std::filesystem::create_directories(dir);
  auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& path) {
  try {
    read_obj(path, "obj");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ObjReader, QuadIsFanTriangulatedWithCornerData) {
  auto p = write_temp("quad.obj",
                      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                      "f 1/1/1 2/2/1 3/3/1 4/4/1\n");
  TriangleMesh m = read_obj(p, "quad");
  EXPECT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.corner_uvs.size(), 6u);
  ASSERT_EQ(m.corner_normals.size(), 6u);
  EXPECT_FLOAT_EQ(m.corner_uvs[4].x, 1);  // triangle 1 = (1,3,4): corner 1 is vertex 3
  EXPECT_FLOAT_EQ(m.corner_uvs[4].y, 1);
  EXPECT_EQ(m.indices[3], 0u);
  EXPECT_EQ(m.indices[4], 2u);
  EXPECT_EQ(m.indices[5], 3u);
}

TEST(ObjReader, NoNormalsMeansFaceted) {
  auto p = write_temp("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  TriangleMesh m = read_obj(p, "tri");
  EXPECT_TRUE(m.corner_normals.empty());
  EXPECT_TRUE(m.corner_uvs.empty());
}

TEST(ObjReader, MissingFile) {
  std::string e = error_of("/nonexistent/dir/none.obj");
  EXPECT_NE(e.find("/nonexistent/dir/none.obj"), std::string::npos);
  EXPECT_NE(e.find("not found"), std::string::npos);
}

TEST(ObjReader, IndexOutOfRangeNamesTheLineAndTheObject) {
  auto p = write_temp("oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# comment\nf 1 2 3\nf 1 2 9\n");
  std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":6:7: object 'obj': face references vertex 9 but the file has 3 'v' records"),
            std::string::npos)
      << e;
}

TEST(ObjReader, NonFinitePosition) {
  auto p = write_temp("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":2:3: object 'obj': coordinate \"nan\" is not finite"), std::string::npos) << e;
}

TEST(ObjReader, EmptyMesh) {
  auto p = write_temp("empty.obj", "v 0 0 0\n");
  EXPECT_NE(error_of(p).find("no faces"), std::string::npos);
}

// The plain reader is as strict as the cage reader: what tinyobjloader used to drop
// silently is an error at its line.
TEST(ObjReader, RefusesWhatItUsedToDrop) {
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  std::string e = error_of(write_temp("short.obj", quad + "f 1 2 3\nf 1 2\n"));
  EXPECT_NE(e.find("short.obj:8:1: object 'obj': face has 2 vertices (need at least 3)"), std::string::npos) << e;
  e = error_of(write_temp("uv_some.obj", quad + "f 1/1 2/1 3/1\nf 1 3 4\n"));
  EXPECT_NE(e.find("uv_some.obj:8:1: object 'obj': face has no 'vt' indices but the face at line 7 has them"),
            std::string::npos)
      << e;
  e = error_of(write_temp("vn_some.obj", quad + "f 1//1 2//1 3//1\nf 1 3 4\n"));
  EXPECT_NE(e.find("vn_some.obj:8:1: object 'obj': face has no 'vn' indices"), std::string::npos) << e;
  e = error_of(write_temp("uv_range.obj", quad + "f 1/1 2/2 3/1\n"));
  EXPECT_NE(e.find("uv_range.obj:7:7: object 'obj': face references uv 2 but the file has 1 'vt' records"),
            std::string::npos)
      << e;
  e = error_of(write_temp("wrap.obj", quad + "f 1 2 4294967299\n"));  // wrapped to 3 before
  EXPECT_NE(e.find("wrap.obj:7:7: object 'obj': vertex index \"4294967299\" is out of range"), std::string::npos) << e;
}

TEST(ObjReader, RepeatedVerticesLeaveOutTheirEmptyTriangles) {
  // A quad that repeats a vertex is the triangle 1 2 3; fan triangle (1, 2, 2) is dropped.
  TriangleMesh m = read_obj(write_temp("rep.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 2 3\n"), "rep");
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
  std::string e = error_of(write_temp("all_rep.obj", "v 0 0 0\nv 1 0 0\nf 1 2 2\nf 1 1 1\n"));
  EXPECT_NE(e.find("every face repeats a vertex"), std::string::npos) << e;
}

TEST(ObjReader, RelativeIndicesAndAZeroNormal) {
  // Negative indices count back; the zero `vn` takes the triangle's own normal (+z).
  TriangleMesh m =
      read_obj(write_temp("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 1 0 0\nf -3//-2 -2//-1 -1//-1\n"), "rel");
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(m.corner_normals.size(), 3u);
  EXPECT_FLOAT_EQ(m.corner_normals[0].z, 1);
  EXPECT_FLOAT_EQ(m.corner_normals[1].x, 1);
}

}  // namespace
}  // namespace dermis
