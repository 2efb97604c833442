// The shared OBJ reader: every index form, relative indices, the policy on ignored and
// refused records, and each bad input as an error at its file:line:col naming the cause.
#include "geometry/obj_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "src/core/error.h"

namespace dermis {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("dermis_obj_file_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string write_temp(const std::string& name, const std::string& text) {
  fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

ObjFile read(const std::string& name, const std::string& text, ObjRecords mode = ObjRecords::all) {
  return read_obj_file(write_temp(name, text), "object 'x': ", mode);
}

/// Every entry of the error that reading `text` gives (empty if it reads).
std::vector<ErrorEntry> errors_of(const std::string& name, const std::string& text, ObjRecords mode = ObjRecords::all) {
  try {
    read(name, text, mode);
  } catch (const Error& e) {
    return e.entries();
  }
  return {};
}

/// The file's single error is at `location` and its message holds `words`.
void expect_error(const std::string& name, const std::string& text, const std::string& location,
                  const std::string& words, ObjRecords mode = ObjRecords::all) {
  SCOPED_TRACE(name);
  std::vector<ErrorEntry> e = errors_of(name, text, mode);
  ASSERT_EQ(e.size(), 1u) << (e.empty() ? std::string("no error") : Error(e).what());
  EXPECT_EQ(e[0].file, (temp_dir() / name).string());
  EXPECT_EQ(e[0].location, location) << e[0].format();
  EXPECT_EQ(e[0].message.rfind("object 'x': ", 0), 0u) << e[0].format();
  EXPECT_NE(e[0].message.find(words), std::string::npos) << e[0].format() << "\nwanted: " << words;
}

const std::string kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST(ObjFile, ReadsEveryIndexForm) {
  const std::string vt = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n", vn = "vn 0 0 1\n";
  ObjFile a = read("v.obj", kQuad + "f 1 2 3 4\n");
  EXPECT_EQ(a.position_indices, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_TRUE(a.uv_indices.empty());
  EXPECT_TRUE(a.normal_indices.empty());
  ObjFile b = read("vvt.obj", kQuad + vt + "f 1/4 2/3 3/2 4/1\n");
  EXPECT_EQ(b.uv_indices, (std::vector<uint32_t>{3, 2, 1, 0}));
  EXPECT_TRUE(b.normal_indices.empty());
  ObjFile c = read("vvn.obj", kQuad + vn + "f 1//1 2//1 3//1 4//1\n");
  EXPECT_TRUE(c.uv_indices.empty());
  EXPECT_EQ(c.normal_indices, (std::vector<uint32_t>{0, 0, 0, 0}));
  ObjFile d = read("vvtvn.obj", kQuad + vt + vn + "f 1/1/1 2/2/1 3/3/1 4/4/1\n");
  EXPECT_EQ(d.uv_indices.size(), 4u);
  EXPECT_EQ(d.normal_indices.size(), 4u);
  EXPECT_EQ(d.uvs[2].x, 1.0f);
  EXPECT_EQ(d.normals[0].z, 1.0f);
  EXPECT_EQ(d.face_lines, (std::vector<int>{10}));
}

TEST(ObjFile, NegativeIndicesCountBackFromTheLastRecordAndForwardReferencesResolve) {
  // Two quads, each written right after its vertices with relative indices.
  ObjFile r = read("relative.obj", kQuad + "vt 0 0\nf -4/-1 -3/-1 -2/-1 -1/-1\n" +
                                       "v 2 0 0\nv 2 1 0\nf -5/1 -1/1 -2/1 -4/1\n" + "f 6/-1 5/-1 2/1 3/1\n");
  EXPECT_EQ(r.face_count(), 3u);
  EXPECT_EQ(std::vector<uint32_t>(r.position_indices.begin(), r.position_indices.begin() + 4),
            (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(std::vector<uint32_t>(r.position_indices.begin() + 4, r.position_indices.begin() + 8),
            (std::vector<uint32_t>{1, 5, 4, 2}));
  // A face may name vertices defined after it (legal OBJ).
  ObjFile f = read("forward.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(f.position_indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(ObjFile, IgnoredRecordsCommentsContinuationsAndLineEnds) {
  ObjFile o = read("policy.obj",
                   "# header\r\n"
                   "mtllib look.mtl\r\n"
                   "o thing\r\ng part\r\ns 1\r\nusemtl skin\r\nmg 1 2\r\n"
                   "v 0 0 0 # inline comment\r\n"
                   "v 1 0 0 1\r\n"            // w
                   "v 1 1 0 0.5 0.2 0.1\r\n"  // vertex colour
                   "v 0 1 0\r\n"
                   "l 1 2\r\np 3\r\nbevel off\r\nlod 1\r\n"
                   "f 1 2 \\\r\n   3 4\r\n"  // continued on the next line
                   "t crease 2/1/0 0 1 2\r\n"
                   "\tf\t1 3 4\t\n"
                   "s off\n");
  ASSERT_EQ(o.positions.size(), 4u);
  EXPECT_EQ(o.positions[2].x, 1.0f);
  EXPECT_EQ(o.face_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(o.face_lines, (std::vector<int>{16, 19}));
  ASSERT_EQ(o.tags.size(), 1u);
  EXPECT_EQ(o.tags[0].line, 18);
  EXPECT_EQ(o.tags[0].tokens, (std::vector<std::string>{"crease", "2/1/0", "0", "1", "2"}));
}

TEST(ObjFile, NumbersAreLocaleFreeAndRangeChecked) {
  EXPECT_EQ(parse_obj_number("+1.5"), 1.5);
  EXPECT_EQ(parse_obj_number("-2e-3"), -2e-3);
  EXPECT_EQ(parse_obj_number("1e-400"), 0.0);  // below the double range: 0
  EXPECT_TRUE(std::isinf(*parse_obj_number("1e400")));
  EXPECT_TRUE(std::isinf(*parse_obj_number("inf")));
  EXPECT_TRUE(std::isnan(*parse_obj_number("nan")));
  for (const char* bad : {"", "1,5", "1.5x", "0x10", "--1", "+-1", "+", "1 "})
    EXPECT_FALSE(parse_obj_number(bad)) << bad;
  EXPECT_EQ(parse_obj_uint("0"), 0u);
  EXPECT_EQ(parse_obj_uint("4294967294"), 4294967294u);
  for (const char* bad : {"4294967295", "99999999999999999999", "-1", "+1", "1.0", "", "7a"})
    EXPECT_FALSE(parse_obj_uint(bad)) << bad;
  // A tiny coordinate reads as 0, not as an error.
  EXPECT_EQ(read("tiny.obj", "v 1e-400 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").positions[0].x, 0.0f);
}

TEST(ObjFileErrors, BadValuesAtTheirLineAndColumn) {
  const std::string tri = "f 1 2 3\n";
  expect_error("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\n" + tri, "2:5", "\"nan\" is not finite");
  expect_error("inf.obj", "v 0 0 0\nv 1 0 -inf\nv 0 1 0\n" + tri, "2:7", "\"-inf\" is not finite");
  expect_error("big.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\n" + tri, "2:3", "\"1e39\" is not finite");
  expect_error("garbage.obj", "v 0 0 0\nv 1 0,5 0\nv 0 1 0\n" + tri, "2:5", "\"0,5\" is not a number");
  expect_error("short_v.obj", "v 0 0\nv 1 0 0\nv 0 1 0\n" + tri, "1:1", "'v' record has 2 values");
  expect_error("long_vt.obj", kQuad + "vt 0 0 0 0\n" + "f 1 2 3\n", "5:1", "'vt' record has 4 values");
  expect_error("short_vn.obj", kQuad + "vn 0 1\n" + "f 1 2 3\n", "5:1", "'vn' record has 2 values");
  expect_error("nan_uv.obj", kQuad + "vt 0 nan\nf 1/1 2/1 3/1\n", "5:6", "\"nan\" is not finite");
  expect_error("nan_normal.obj", kQuad + "vn nan 0 1\nf 1//1 2//1 3//1\n", "5:4", "\"nan\" is not finite");
}

TEST(ObjFileErrors, BadIndicesAtTheirLineAndColumn) {
  expect_error("zero.obj", kQuad + "f 1 0 3\n", "5:5", "index 0 is invalid");
  expect_error("overflow.obj", kQuad + "f 1 2 99999999999999999999\n", "5:7", "out of range");
  expect_error("u32.obj", kQuad + "f 1 2 4294967296\n", "5:7", "out of range");  // would wrap to 0
  expect_error("past.obj", kQuad + "f 1 2 5\n", "5:7", "face references vertex 5 but the file has 4 'v' records");
  expect_error("relative.obj", kQuad + "f -1 -2 -5\n", "5:9", "relative vertex index -5 reaches before the first");
  expect_error("uv_past.obj", kQuad + "vt 0 0\nf 1/1 2/2 3/1\n", "6:7", "face references uv 2 but the file has 1 'vt'");
  expect_error("normal_none.obj", kQuad + "f 1//1 2//1 3//1\n", "5:3", "normal 1 but the file has 0 'vn'");
  expect_error("not_int.obj", kQuad + "f 1 2.0 3\n", "5:5", "\"2.0\" is not an integer");
  expect_error("bad_corner.obj", kQuad + "vt 0 0\nf 1/1/1/1 2 3\n", "6:3", "is not v, v/vt, v//vn or v/vt/vn");
  expect_error("mixed.obj", kQuad + "vt 0 0\nf 1/1 2/1 3\n", "6:11", "mixes index forms");
}

TEST(ObjFileErrors, FacesRecordsAndCornerForms) {
  expect_error("two.obj", kQuad + "f 1 2 3\nf 1 2\n", "6:1", "face has 2 vertices (need at least 3)");
  expect_error("uv_some.obj", kQuad + "vt 0 0\nf 1/1 2/1 3/1\nf 1 3 4\n", "7:1",
               "face has no 'vt' indices but the face at line 6 has them");
  expect_error("uv_late.obj", kQuad + "vt 0 0\nf 1 2 3\nf 1/1 3/1 4/1\n", "7:1",
               "face has 'vt' indices but the face at line 6 has none");
  expect_error("vn_some.obj", kQuad + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n", "7:1", "no 'vn' indices");
  expect_error("unknown.obj", kQuad + "f 1 2 3\nvx 1 2 3\n", "6:1", "unknown record \"vx\"");
  expect_error("freeform.obj", kQuad + "f 1 2 3\ncstype bspline\n", "6:1", "free-form geometry");
  expect_error("vp.obj", kQuad + "vp 0.5 0.5\nf 1 2 3\n", "5:1", "free-form geometry ('vp' records)");
  expect_error("no_faces.obj", kQuad, "", "file has no faces");
  expect_error("empty.obj", "", "", "file has no faces");
  expect_error("binary.obj",
               std::string("v 0 0 0\n\x7f"
                           "ELF\x01\x02\n",
                           14),
               "2:1", "unknown record \"?ELF");
}

TEST(ObjFileErrors, LargeFacesAreReadUpToTheValenceLimit) {
  std::string ring, face = "f";
  for (int i = 0; i < 300; ++i) {
    ring += "v " + std::to_string(std::cos(i * 0.021)) + " " + std::to_string(std::sin(i * 0.021)) + " 0\n";
    face.append(" ").append(std::to_string(i + 1));
  }
  EXPECT_EQ(read("big_face.obj", ring + face + "\n").face_sizes[0], 300u);  // more than 255
  std::string huge = "v 0 0 0\nf";
  for (uint32_t i = 0; i <= kMaxObjFaceCorners; ++i) huge += " 1";
  expect_error("huge_face.obj", huge + "\n", "2:1", "face has 65536 vertices (at most 65535)");
}

TEST(ObjFileErrors, ManyErrorsAreReportedTogetherUpToTwenty) {
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (int i = 0; i < 100; ++i) text += "v nan 0 0\n";
  text += "f 1 2 3\n";
  std::vector<ErrorEntry> e = errors_of("many.obj", text);
  EXPECT_EQ(e.size(), 20u);
  EXPECT_EQ(e[0].location, "4:3");
  EXPECT_EQ(e[19].location, "23:3");
}

TEST(ObjFileErrors, PositionsOnlySkipsOtherRecordsButChecksVertices) {
  ObjFile p = read("pose.obj", kQuad + "f 1 2 9\nwhatever\nvt nan\n", ObjRecords::positions_only);
  EXPECT_EQ(p.positions.size(), 4u);
  EXPECT_EQ(p.face_count(), 0u);
  expect_error("pose_nan.obj", "v 0 0 0\nv inf 0 0\n", "2:3", "not finite", ObjRecords::positions_only);
  expect_error("pose_empty.obj", "f 1 2 3\n", "", "no 'v' records", ObjRecords::positions_only);
}

TEST(ObjFileErrors, OnlyRegularFilesAreRead) {
  auto refused = [](const std::string& path, const std::string& words) {
    SCOPED_TRACE(path);
    auto start = std::chrono::steady_clock::now();
    try {
      read_obj_file(path, "object 'x': ");
      ADD_FAILURE() << "read " << path;
    } catch (const Error& e) {
      EXPECT_EQ(e.entries().at(0).file, path);
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    // A FIFO without a writer must not block the reader.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  };
  refused((temp_dir() / "no_such.obj").string(), "OBJ file not found");
  fs::create_directories(temp_dir() / "dir.obj");
  refused((temp_dir() / "dir.obj").string(), "is a directory, not a regular file");
  std::string fifo = (temp_dir() / "fifo.obj").string();
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo, "is a FIFO, not a regular file");
  refused("/dev/null", "is a character device, not a regular file");
  // A symbolic link to a regular file is read.
  std::string target = write_temp("target.obj", kQuad + "f 1 2 3\n"), link = (temp_dir() / "link.obj").string();
  fs::remove(link);
  fs::create_symlink(target, link);
  EXPECT_EQ(read_obj_file(link, "").face_count(), 1u);
}

}  // namespace
}  // namespace dermis
