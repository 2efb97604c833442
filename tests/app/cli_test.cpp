// End-to-end tests of the `dermis` executable: exit codes, error messages that name the
// file and the place, nothing written on failure, every example renders.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/io/image_input.h"

namespace fs = std::filesystem;

namespace {

struct CliResult {
  int code = -1;
  std::string out, err;
};

std::string bin() {
  const char* b = std::getenv("DERMIS_BIN");
  return std::string(b ? b : "build/bin") + "/dermis";
}
std::string src() {
  const char* s = std::getenv("DERMIS_SOURCE");
  return s ? s : ".";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dermis_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CliResult run(const std::string& args) {
  fs::path d = scratch("io");
  std::string cmd = bin() + " " + args + " >" + (d / "out").string() + " 2>" + (d / "err").string() + " </dev/null";
  int st = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(d / "out");
  r.err = slurp(d / "err");
  fs::remove_all(d);
  return r;
}

TEST(Cli, VersionAndHelp) {
  CliResult v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("dermis "), std::string::npos);
  CliResult h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("render"), std::string::npos);
  CliResult rh = run("render --help");
  EXPECT_EQ(rh.code, 0);
  EXPECT_NE(rh.out.find("--spp"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("render").code, 2);
  std::string shot = src() + "/examples/01_demo/shot.json";
  CliResult res = run("render " + shot + " --res 10by10");
  EXPECT_EQ(res.code, 2);
  EXPECT_NE(res.err.find("--res"), std::string::npos);
  CliResult fr = run("render " + shot + " --frames 5-2");
  EXPECT_EQ(fr.code, 2);
  EXPECT_NE(fr.err.find("--frames"), std::string::npos);
  EXPECT_EQ(run("render " + shot + " --spp 0").code, 2);
  CliResult missing = run("render /nonexistent/shot.json");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/shot.json"), std::string::npos);
}

// Every bad shot through the command line (exit 2, each error, nothing written):
// tests/scene/bad_input_test.cpp, over tests/scenes/bad/EXPECTED.tsv.

std::string small_render(const fs::path& out, const std::string& extra) {
  std::string shot = src() + "/examples/01_demo/shot.json";
  return "render " + shot + " --res 48x27 --spp 4 --quiet -o " + (out / "f.####.exr").string() + " " + extra;
}

TEST(Cli, RendersExrAndPreviewAndLeavesNoTemporaries) {
  fs::path out = scratch("ok");
  CliResult r = run(small_render(out, "--frames 3-4"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  // Two frames (EXR and preview), the frames' contact sheet and the stats records.
  std::vector<std::string> want{"f.0003.exr", "f.0003.png",    "f.0004.exr",
                                "f.0004.png", "f.contact.png", "f.stats.jsonl"};
  EXPECT_EQ(names, want);
  dermis::Image img = dermis::read_image((out / "f.0003.exr").string());
  EXPECT_EQ(img.width, 48);
  EXPECT_EQ(img.height, 27);
  fs::remove_all(out);
}

TEST(Cli, RendersFromTheShotsOwnFolderIntoAFolderNotYetThere) {
  // `cd shots && dermis render shot.json` with render.output "out/f.####.exr": the folder
  // "out" (relative, no parent) is made beside the shot. It was refused as "cannot create
  // folder out".
  fs::path d = scratch("here");
  std::ofstream(d / "shot.json") << R"({"version": 1,
    "render": {"resolution": [16, 9], "spp": 1, "output": "out/f.####.exr"},
    "camera": {"fov": 40, "look_at": {"eye": [0, 1, 4], "target": [0, 0, 0]}},
    "lights": [{"type": "environment", "intensity": 1}],
    "materials": {"m": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
    "objects": [{"name": "floor", "mesh": ")" +
                              (fs::absolute(src()) / "examples/01_demo/meshes/floor.obj").string() +
                              R"(", "material": "m"}]})";
  const std::string cmd = "cd " + d.string() + " && " + fs::absolute(bin()).string() +
                          " render shot.json --quiet --no-preview >out.txt 2>err.txt </dev/null";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0) << slurp(d / "err.txt");
  EXPECT_TRUE(fs::exists(d / "out" / "f.0001.exr")) << slurp(d / "err.txt");
  fs::remove_all(d);
}

TEST(Cli, ThreadCountDoesNotChangePixels) {
  fs::path a = scratch("t1"), b = scratch("t2");
  ASSERT_EQ(run(small_render(a, "--threads 1")).code, 0);
  ASSERT_EQ(run(small_render(b, "--threads 2")).code, 0);
  dermis::Image ia = dermis::read_image((a / "f.0001.exr").string());
  dermis::Image ib = dermis::read_image((b / "f.0001.exr").string());
  ASSERT_EQ(ia.pixels.size(), ib.pixels.size());
  EXPECT_EQ(std::memcmp(ia.pixels.data(), ib.pixels.data(), ia.pixels.size() * sizeof(float)), 0);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Cli, ProgressIsPlainLinesWhenNotATerminal) {
  fs::path out = scratch("progress");
  std::string shot = src() + "/examples/01_demo/shot.json";
  CliResult r = run("render " + shot + " --res 64x36 --spp 2 -o " + (out / "f.####.exr").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  EXPECT_NE(r.out.find("100%"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  fs::remove_all(out);
}

TEST(Cli, EveryExampleRendersAtLowResolution) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(src()) / "examples")) {
    fs::path shot = e.path() / "shot.json";
    if (!fs::exists(shot)) continue;
    ++n;
    fs::path out = scratch("ex");
    CliResult r = run("render " + shot.string() + " --res 64x36 --spp 2 --quiet -o " + (out / "f.####.exr").string());
    EXPECT_EQ(r.code, 0) << shot << "\n" << r.err;
    // Each example renders its own frame range (one frame each).
    bool any = false;
    for (const auto& f : fs::directory_iterator(out)) any = any || f.path().extension() == ".exr";
    EXPECT_TRUE(any) << shot;
    fs::remove_all(out);
  }
  EXPECT_GE(n, 1);
}

}  // namespace
