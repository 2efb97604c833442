// `dermis render` on subdivision shots: every kind of bad cage or OBJ file (and a triangle
// budget exceeded) exits 2 naming the object and the problem and writes nothing; a good
// shot with uniform, adaptive and Loop objects renders, and so does the non-manifold corpus.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string err;
};

std::string source_dir() {
  const char* s = std::getenv("DERMIS_SOURCE");
  return s ? s : ".";
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dermis_subdiv_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// `dermis render <shot> -o <out>/f.####.exr --quiet`, with stderr captured.
Result render(const fs::path& shot, const fs::path& out) {
  const char* b = std::getenv("DERMIS_BIN");
  fs::path err = out.parent_path() / (out.filename().string() + ".stderr");
  std::string cmd = std::string(b ? b : "build/bin") + "/dermis render " + shot.string() + " -o " +
                    (out / "f.####.exr").string() + " --quiet >/dev/null 2>" + err.string() + " </dev/null";
  int st = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(err);
  return r;
}

struct BadCage {
  std::string shot;                  ///< tests/scenes/bad_cages/<shot>.json
  std::string object;                ///< the object's name in that shot
  std::vector<std::string> problem;  ///< all in stderr
};

const std::vector<BadCage> kBadCages = {
    {"index_out_of_range",
     "index-out-of-range",
     {"index_out_of_range.obj:12:", "face references vertex 9 but the file has 8 'v' records"}},
    {"two_vertex_face", "two-vertex-face", {"two_vertex_face.obj:16", "face has 2 vertices (need at least 3)"}},
    {"nan_position", "nan-position", {"nan_position.obj:4", "\"nan\" is not finite"}},
    {"loop_on_quads", "loop-on-quads", {"face 0 has 4 vertices", "the loop scheme needs triangles"}},
    {"crease_missing_edge",
     "crease-missing-edge",
     {"crease_missing_edge.obj:16", "crease (0, 6) names an edge that does not exist"}},
    {"budget",
     "budget",
     {"subdivision level 6", "estimated 49152 triangles", "budget of 10000", "render.max_triangles"}},
    {"seq_topology",
     "seq-topology",
     {"seq_topology.0002.obj", "seq_topology.0001.obj", "changes topology", "9 cage vertices", "has 8"}},
    {"seq_nan", "seq-nan", {"seq_nan.0002.obj:3", "\"inf\" is not finite"}},
    // The shared OBJ reader, for cages and plain meshes alike.
    {"hedit", "hedit", {"hedit.obj:16:", "tag 'vertexedit'", "OpenSubdiv 3 has no hierarchical edits"}},
    {"index_overflow", "index-overflow", {"index_overflow.obj:12:7:", "\"4294967297\" is out of range"}},
    {"plain_uv_some",
     "plain-uv-some",
     {"plain_uv_some.obj:19:1:", "face has no 'vt' indices but the face at line 14 has them"}},
};

TEST(SubdivCli, EachBadCageExitsTwoNamingTheObjectAndTheProblemAndWritesNothing) {
  fs::path dir = fs::path(source_dir()) / "tests/scenes/bad_cages";
  ASSERT_TRUE(fs::is_directory(dir));
  std::set<std::string> covered;
  for (const BadCage& c : kBadCages) {
    SCOPED_TRACE(c.shot);
    covered.insert(c.shot + ".json");
    fs::path out = fresh_dir(c.shot);
    Result r = render(dir / (c.shot + ".json"), out);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("object '" + c.object + "'"), std::string::npos) << r.err;
    for (const std::string& w : c.problem)
      EXPECT_NE(r.err.find(w), std::string::npos) << "missing \"" << w << "\" in:\n" << r.err;
    EXPECT_EQ(r.err.find("render failed"), std::string::npos) << r.err;  // bad input, not a crash
    EXPECT_TRUE(fs::is_empty(out)) << c.shot << " wrote output";
    fs::remove_all(out);
  }
  // Every shot of the directory is one of the cases above.
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    EXPECT_TRUE(covered.count(e.path().filename().string())) << e.path() << " has no case here";
  }
}

TEST(SubdivCli, NonManifoldCorpusRenders) {
  // Fins, flipped faces, touching pieces, quad poles, a 100-face edge, collapsed faces.
  fs::path out = fresh_dir("nonmanifold");
  Result r = render(fs::path(source_dir()) / "tests/scenes/meshes/nonmanifold/corpus.json", out);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "f.0001.exr"));
  fs::remove_all(out);
}

TEST(SubdivCli, UniformAdaptiveAndLoopObjectsRender) {
  fs::path out = fresh_dir("good");
  Result r = render(fs::path(source_dir()) / "tests/scenes/subdiv.json", out);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "f.0001.exr"));
  fs::remove_all(out);
}

}  // namespace
