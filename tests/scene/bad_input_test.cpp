// The bad-input matrix through the command line: `dermis render` on every shot of
// tests/scenes/bad exits 2, prints exactly the errors that EXPECTED.tsv lists for it (file,
// place and cause), never reports a crash or a render failure, and leaves the output folder
// empty. Plus the inputs that cannot be committed as files: a pipe as the shot.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/scene/bad_manifest.h"

namespace fs = std::filesystem;

namespace {

const std::string kBad = std::string(DERMIS_TEST_SCENES) + "/bad";

struct CliRun {
  int code = -1;  ///< exit status, or -1 when killed by a signal
  std::string err;
};

std::string bin() {
  const char* b = std::getenv("DERMIS_BIN");
  return std::string(b ? b : "build/bin") + "/dermis";
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("dermis_bad_input_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// `dermis render <shot> -o <out>/f.####.exr --quiet` with stderr captured; `timeout` kills
/// a hang (status 124).
CliRun render(const std::string& shot, const fs::path& out) {
  fs::path err = out.parent_path() / (out.filename().string() + ".stderr");
  std::string cmd = "timeout 60 " + bin() + " render '" + shot + "' -o '" + (out / "f.####.exr").string() +
                    "' --quiet >/dev/null 2>'" + err.string() + "' </dev/null";
  int st = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(err);
  return r;
}

/// The error lines of a run: a problem the render stage finds (building a frame's scene)
/// is reported by the batch loop as "dermis: frame F failed: <error>" and counted in its
/// summary line; the error itself is what the manifest lists.
std::vector<std::string> lines(const std::string& s) {
  static const std::regex frame_failed(R"(^dermis: frame -?[0-9]+ failed: )");
  static const std::regex summary(R"(^dermis: [0-9]+ of [0-9]+ frames? failed: )");
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);) {
    if (l.empty() || std::regex_search(l, summary)) continue;
    out.push_back(std::regex_replace(l, frame_failed, ""));
  }
  return out;
}

std::vector<std::string> manifest_files() {
  std::vector<std::string> files;
  for (const dermis::test::BadRow& r : dermis::test::read_bad_manifest(kBad))
    if (files.empty() || files.back() != r.file) files.push_back(r.file);
  return files;
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, ExitsTwoPrintingEachErrorAndWritesNothing) {
  const std::string& file = GetParam();
  std::vector<dermis::test::BadRow> rows;
  for (const dermis::test::BadRow& r : dermis::test::read_bad_manifest(kBad))
    if (r.file == file) rows.push_back(r);
  ASSERT_FALSE(rows.empty());
  std::string shot = kBad + "/" + file;
  fs::path out = fresh_dir(fs::path(file).stem().string());
  CliRun r = render(shot, out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.find("render failed"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal check failed"), std::string::npos) << r.err;
  std::vector<std::string> printed = lines(r.err);
  ASSERT_EQ(printed.size(), rows.size()) << r.err;
  for (size_t i = 0; i < rows.size(); ++i)
    EXPECT_TRUE(dermis::test::matches(printed[i], rows[i], shot, kBad))
        << printed[i] << "\nwanted (EXPECTED.tsv:" << rows[i].line
        << "): " << dermis::test::expected_prefix(rows[i], shot, kBad) << "..." << rows[i].message;
  EXPECT_TRUE(fs::is_empty(out)) << file << " wrote output";
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Matrix, BadInput, ::testing::ValuesIn(manifest_files()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = fs::path(i.param).stem().string();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(BadInputMatrix, HasAtLeastSixtyCasesCoveringEveryFamily) {
  std::vector<dermis::test::BadRow> rows = dermis::test::read_bad_manifest(kBad);
  EXPECT_GE(manifest_files().size(), 60u);
  std::map<std::string, int> families;
  for (const auto& r : rows) {
    std::string loc = r.location;
    std::string family = loc.empty() || loc[0] != '/' ? "text" : loc.substr(1, loc.find('/', 1) - 1);
    if (r.render) family += " (render)";
    ++families[family];
  }
  for (const char* f : {"text", "render", "camera", "lights", "materials", "objects", "color"})
    EXPECT_GT(families[f], 0) << "no case for " << f;
}

TEST(BadInputFiles, APipeAsTheShotIsRefusedWithoutBlocking) {
  fs::path dir = fresh_dir("fifo");
  fs::path fifo = dir / "shot.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::path out = dir / "out";
  fs::create_directories(out);
  CliRun r = render(fifo.string(), out);
  EXPECT_EQ(r.code, 2) << r.err;  // 124 would be the timeout of a blocked read
  EXPECT_NE(r.err.find(fifo.string() + ": cannot open shot file: it is not a regular file"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(out));
  fs::remove_all(dir);
}

}  // namespace
