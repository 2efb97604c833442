// Image textures through `dermis render`: converted once per content (a second render
// converts nothing), deterministic at any thread count, and every bad texture (missing,
// unreadable, unknown colour space, malformed UDIM token) exits 2 before rendering, naming
// the material's key, with nothing written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/io/image_input.h"

namespace fs = std::filesystem;

namespace dermis {
namespace {

struct CliResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("dermis_tex_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
};

CliResult run(const std::string& args, const fs::path& dir) {
  const char* b = std::getenv("DERMIS_BIN");
  const std::string bin = std::string(b ? b : "build/bin") + "/dermis";
  const std::string cmd = "DERMIS_TEXTURE_CACHE=" + (dir / "cache").string() + " " + bin + " " + args + " >" +
                          (dir / "stdout").string() + " 2>" + (dir / "stderr").string() + " </dev/null";
  const int st = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

void write_png(const fs::path& p, int w, int h) {
  std::vector<float> px(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* q = &px[(size_t(y) * w + x) * 3];
      q[0] = float(x) / float(w - 1);
      q[1] = float(y) / float(h - 1);
      q[2] = ((x / 4 + y / 4) % 2) ? 0.9f : 0.2f;
    }
  auto out = OIIO::ImageOutput::create(p.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(p.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

/// A UV-mapped square facing the camera and a shot whose material `m` has `albedo` and
/// extra keys `extra`.
fs::path write_shot(const fs::path& dir, const std::string& albedo, const std::string& extra = "") {
  std::ofstream(dir / "plane.obj") << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
  const fs::path shot = dir / "shot.json";
  std::ofstream(shot) << R"({"version": 1,
    "render": {"resolution": [48, 32], "spp": 2, "output": "out/f.####.exr"},
    "camera": {"fov": 40, "look_at": {"eye": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0]}},
    "lights": [{"type": "distant", "direction": [0, 0, -1], "intensity": 2}],
    "materials": {"m": {"type": "diffuse", "albedo": )"
                      << albedo << extra << R"(}},
    "objects": [{"name": "plane", "mesh": "plane.obj", "material": "m"}]})";
  return shot;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

int tx_count(const fs::path& cache) {
  int n = 0;
  if (!fs::exists(cache)) return 0;
  for (const auto& e : fs::directory_iterator(cache)) n += e.path().extension() == ".tx";
  return n;
}

TEST(TextureCli, ConvertedOnceAndDeterministic) {
  Scratch s("once");
  write_png(s.dir / "paint.png", 64, 64);
  const fs::path shot = write_shot(s.dir, R"({"texture": "paint.png"})");
  CliResult first = run("render " + shot.string() + " --threads 1", s.dir);
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_TRUE(has(first.out, "textures: converted 1 of 1 files")) << first.out;
  EXPECT_TRUE(has(first.out, "texture lookups/s")) << first.out;
  EXPECT_EQ(tx_count(s.dir / "cache"), 1);
  fs::rename(s.dir / "out" / "f.0001.exr", s.dir / "one_thread.exr");
  // A second render: nothing converted, same pixels at another thread count.
  CliResult second = run("render " + shot.string() + " --threads 2", s.dir);
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_FALSE(has(second.out, "converted")) << second.out;
  EXPECT_EQ(tx_count(s.dir / "cache"), 1);
  Image a = read_image_channels((s.dir / "one_thread.exr").string());
  Image b = read_image_channels((s.dir / "out" / "f.0001.exr").string());
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
  // The texture shows: the left of the image is darker in red than the right.
  Image c = read_image_channels((s.dir / "out" / "f.0001.exr").string());
  EXPECT_LT(c.pixel(14, 16)[0], c.pixel(34, 16)[0]);
}

/// Runs a bad shot and checks: exit 2, each fragment in stderr, nothing written.
void expect_bad(const fs::path& dir, const fs::path& shot, const std::vector<std::string>& fragments) {
  CliResult r = run("render " + shot.string(), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  for (const auto& f : fragments) EXPECT_TRUE(has(r.err, f)) << "missing \"" << f << "\" in:\n" << r.err;
  EXPECT_FALSE(fs::exists(dir / "out")) << "something was written";
  EXPECT_FALSE(has(r.out, "100%")) << "rendered: " << r.out;
}

TEST(TextureCli, BadTexturesExitTwoBeforeRendering) {
  Scratch s("bad");
  write_png(s.dir / "ok.png", 8, 8);
  std::ofstream(s.dir / "broken.png") << "\x89PNG but not really an image";
  expect_bad(s.dir, write_shot(s.dir, R"({"texture": "nope.png"})"),
             {"shot.json: /materials/m/albedo/texture: ", "no such texture file"});
  expect_bad(s.dir, write_shot(s.dir, R"({"texture": "broken.png"})"),
             {"/materials/m/albedo/texture: cannot read texture", "broken.png"});
  expect_bad(s.dir, write_shot(s.dir, R"({"texture": "ok.png", "colorspace": "sRGB Textur"})"),
             {"/materials/m/albedo/colorspace: unknown colour space \"sRGB Textur\"", "sRGB - Texture"});
  expect_bad(s.dir, write_shot(s.dir, R"({"texture": "ok.<udim>.png"})"),
             {"/materials/m/albedo/texture: bad UDIM pattern"});
  expect_bad(s.dir, write_shot(s.dir, R"({"texture": "ok.<UDIM>.png"})"),
             {"/materials/m/albedo/texture: no tile of the UDIM texture"});
  // Every texture problem of the shot at once.
  expect_bad(
      s.dir,
      write_shot(s.dir, R"({"texture": "broken.png"})",
                 R"(, "bump": {"texture": "ok.png", "colorspace": "nope"}, "bump_scale": 0.01)"),
      {"/materials/m/albedo/texture: cannot read texture", "/materials/m/bump/colorspace: unknown colour space"});
}

}  // namespace
}  // namespace dermis
