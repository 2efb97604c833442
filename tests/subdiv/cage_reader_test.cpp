// OBJ cages: n-gons, face-varying UVs, every tag, and errors at their file and line.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"
#include "tests/subdiv/test_cages.h"

namespace dermis {
namespace {

const char* kCube =
    "# cube with a pentagon-free mix of tags\n"
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\n"
    "f 1/1 4/2 3/3 2/4\n"
    "f 5/1 6/2 7/3 8/4\n"
    "f 1/1 2/2 6/3 5/4\n"
    "f 3/1 4/2 8/3 7/4\n"
    "f 1/1 5/2 8/3 4/4\n"
    "f 2/1 3/2 7/3 6/4\n";

TEST(CageReader, ReadsFacesUvsAndEveryTag) {
  std::string text = std::string(kCube) +
                     "t crease 3/1/0 4 5 6 10\n"  // chain 4-5-6, infinitely sharp
                     "t crease 2/1/0 0 1 2.5\n"
                     "t corner 2/2/0 2 3 1.5 inf\n"
                     "t hole 1/0/0 3\n"
                     "t interpolateboundary 1/0/0 2\n"
                     "t facevaryingboundary 1/0/0 3\n"
                     "t creasemethod 0/0/1 chaikin\n"
                     "t smoothtriangles 0/0/1 smooth\n";
  Cage c = read_cage_obj(test::write_temp("tags.obj", text), "box");
  EXPECT_EQ(c.name, "box");
  EXPECT_EQ(c.positions.size(), 8u);
  EXPECT_EQ(c.face_count(), 6u);
  EXPECT_EQ(c.face_vertex_indices[1], 3u);  // 1-based in the file, 0-based here
  EXPECT_EQ(c.uvs.size(), 4u);
  EXPECT_EQ(c.uv_indices.size(), 24u);
  EXPECT_EQ(c.face_lines[0], 15);
  ASSERT_EQ(c.creases.size(), 3u);
  EXPECT_EQ(c.creases[0].v0, 4u);
  EXPECT_EQ(c.creases[1].v1, 6u);
  EXPECT_EQ(c.creases[1].sharpness, 10.0f);
  EXPECT_EQ(c.creases[2].sharpness, 2.5f);
  EXPECT_EQ(c.creases[2].line, 22);
  ASSERT_EQ(c.corners.size(), 2u);
  EXPECT_EQ(c.corners[0].sharpness, 1.5f);
  EXPECT_TRUE(std::isinf(c.corners[1].sharpness));
  ASSERT_EQ(c.holes.size(), 1u);
  EXPECT_EQ(c.holes[0].face, 3u);
  EXPECT_EQ(c.interpolate_boundary, BoundaryInterpolation::edge);
  EXPECT_EQ(c.face_varying_boundary, FaceVaryingInterpolation::corners_plus2);
  EXPECT_EQ(c.crease_method, CreaseMethod::chaikin);
  EXPECT_EQ(c.smooth_triangles, true);
  SubdivSettings s;
  s.level = 2;
  EXPECT_EQ(Tessellator(c, s).triangle_count(), 5u * 32);  // the hole is gone
}

TEST(CageReader, NgonsAndTagsAfterTheLastGroupAreKept) {
  // tinyobjloader drops `t` records that follow the last face group; we do not.
  std::string text =
      "o prism\n"
      "v 1 0 -1\nv 0.309 0.951 -1\nv -0.809 0.588 -1\nv -0.809 -0.588 -1\nv 0.309 -0.951 -1\n"
      "v 1 0 1\nv 0.309 0.951 1\nv -0.809 0.588 1\nv -0.809 -0.588 1\nv 0.309 -0.951 1\n"
      "f 5 4 3 2 1\nf 6 7 8 9 10\n"
      "g sides\n"
      "f 1 2 7 6\nf 2 3 8 7\nf 3 4 9 8\nf 4 5 10 9\nf 5 1 6 10\n"
      "g tags\n"
      "t crease 2/1/0 5 6 3\n"
      "t hole 1/0/0 6\n";
  Cage c = read_cage_obj(test::write_temp("prism.obj", text), "prism");
  EXPECT_EQ(c.face_count(), 7u);
  EXPECT_EQ(c.face_vertex_counts[0], 5u);
  EXPECT_EQ(c.face_vertex_indices[0], 4u);
  ASSERT_EQ(c.creases.size(), 1u);
  ASSERT_EQ(c.holes.size(), 1u);
  EXPECT_TRUE(c.uvs.empty());
}

TEST(CageReader, ReadsPositionsOfAnotherPose) {
  std::string a = test::write_temp("pose_a.obj", kCube);
  std::string b = test::write_temp("pose_b.obj", "v 0 0 0\nv 1 2 3\n# comment\nv 4 5 6 0.5 0.5 0.5\n");
  EXPECT_EQ(read_cage_positions(a).size(), 8u);
  std::vector<Vec3> p = read_cage_positions(b);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].z, 3.0f);
  EXPECT_EQ(p[2].x, 4.0f);
}

/// The error a file gives: its first entry's file, line and message.
ErrorEntry error_for(const std::string& file, const std::string& text, bool positions_only = false) {
  std::string path = test::write_temp(file, text);
  try {
    if (positions_only)
      read_cage_positions(path);
    else
      read_cage_obj(path, "thing");
  } catch (const Error& e) {
    return e.entries().at(0);
  }
  return {"", "", "no error"};
}

void expect_entry(const ErrorEntry& e, const std::string& line, const std::string& words, bool names_object = true) {
  EXPECT_NE(e.file.find("dermis_subdiv_test"), std::string::npos) << e.format();
  if (names_object) {
    EXPECT_EQ(e.message.rfind("object 'thing': ", 0), 0u) << e.format();
  }
  EXPECT_EQ(e.location, line) << e.format();
  EXPECT_NE(e.message.find(words), std::string::npos) << e.format();
}

TEST(CageReaderErrors, NameTheFileAndLine) {
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  // Records: the shared OBJ reader's errors at line:column.
  expect_entry(error_for("nan.obj", "v 0 0 0\nv nan 1 0\nv 1 1 0\nf 1 2 3\n"), "2:3", "not finite");
  expect_entry(error_for("garbage.obj", "v 0 0 0\nv 1 x 0\nv 1 1 0\nf 1 2 3\n"), "2:5", "not a number");
  expect_entry(error_for("short.obj", quad + "f 1 2 3 4\nf 1 2\n"), "6:1", "2 vertices");
  expect_entry(error_for("range.obj", quad + "f 1 2 3 9\n"), "5:9", "references vertex 9");
  expect_entry(error_for("overflow.obj", quad + "f 1 2 3 4294967297\n"), "5:9", "out of range");
  expect_entry(error_for("uvpart.obj", quad + "vt 0 0\nf 1/1 2/1 3/1\nf 1 3 4\n"), "7:1", "no 'vt' indices");
  // Tags: at their line.
  expect_entry(error_for("tagname.obj", quad + "f 1 2 3 4\nt sharpen 1/0/0 1\n"), "6", "unknown tag");
  expect_entry(error_for("tagcount.obj", quad + "f 1 2 3 4\nt crease 2/1/0 0 1\n"), "6", "announces 3 values");
  expect_entry(error_for("tagint.obj", quad + "f 1 2 3 4\nt crease 2/1/0 a 1 2\n"), "6", "\"a\" is not");
  expect_entry(error_for("tagwrap.obj", quad + "f 1 2 3 4\nt corner 1/1/0 4294967296 2\n"), "6",
               "\"4294967296\" is not a non-negative integer index");
  expect_entry(error_for("tagedge.obj", quad + "f 1 2 3 4\nt crease 2/1/0 0 2 4\n"), "6", "edge that does not exist");
  expect_entry(error_for("taghole.obj", quad + "f 1 2 3 4\nt hole 1/0/0 1\n"), "6", "hole names face 1");
  expect_entry(error_for("tagib.obj", quad + "f 1 2 3 4\nt interpolateboundary 1/0/0 7\n"), "6", "out of range");
  expect_entry(error_for("pose.obj", "v 0 0 0\nv inf 0 0\n", true), "2:3", "not finite", false);
  try {
    read_cage_obj("/nonexistent/dermis/cage.obj", "thing");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.entries().at(0).file, "/nonexistent/dermis/cage.obj");
    EXPECT_NE(std::string(e.what()).find("object 'thing': OBJ file not found"), std::string::npos) << e.what();
  }
}

TEST(CageReaderErrors, HierarchicalEditsAreRefusedNamingOpenSubdiv3) {
  // The tag forms of OpenSubdiv's hierarchical-edit regression shapes (catmark_square_hedit*).
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  for (const char* tag : {"t vertexedit 4/3/3 3 0 1 2 0 0 1 add P value\n",
                          "t edgeedit 4/1/3 3 0 1 0 10 set P sharpness\n", "t faceedit 4/0/1 3 0 1 1 hole\n"}) {
    SCOPED_TRACE(tag);
    expect_entry(error_for("hedit.obj", quad + tag), "6", "OpenSubdiv 3 has no hierarchical edits");
  }
}

TEST(CageReaderErrors, SeveralProblemsAreReportedTogether) {
  std::string path = test::write_temp("many.obj", "v 0 0 0\nv nan 0 0\nv 1 1 0\nv 1 inf 0\nf 1 2\n");
  try {
    read_cage_obj(path, "thing");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.entries().size(), 3u) << e.what();
  }
}

}  // namespace
}  // namespace dermis
