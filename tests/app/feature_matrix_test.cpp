// Every combination of the renderer's features, rendered end to end through the `dermis`
// executable at a tiny resolution: how the object moves × the shutter × its material (the
// coated ones with an image albedo and bump, blurred through the probes) × a
// neighbour of the same subsurface set × the thread count. The combinations are generated
// from a list of axes: a new feature adds one axis (a name and its options, each option an
// edit of the shot) and is then tested with every other one.
//
// Each combination asserts: exit 0, finite pixels, the object covers pixels, the sss AOV is
// non-zero on it for subsurface materials, and with 2 threads the pixels are bit-identical
// to the 1-thread render.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "src/io/image_input.h"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

std::string bin() {
  const char* b = std::getenv("DERMIS_BIN");
  return std::string(b ? b : "build/bin") + "/dermis";
}

/// A shot under construction: the JSON and the extra command-line arguments.
struct ShotSpec {
  json shot;
  std::string args;
  bool subsurface = false;
  int threads = 1;
};

struct Option {
  std::string name;
  std::function<void(ShotSpec&)> apply;
};
struct Axis {
  std::string name;
  std::vector<Option> options;
};

// ---- assets, written once per test process into a scratch folder ----

/// An axis-aligned box as an OBJ with outward faces (quads), shifted by `dx`, `dy`.
std::string box_obj(float dx, float dy, float s) {
  std::ostringstream o;
  for (int i = 0; i < 8; ++i)
    o << "v " << dx + ((i & 1) ? s : -s) << " " << dy + ((i & 2) ? s : -s) << " " << ((i & 4) ? s : -s) << "\n";
  // Each face maps the whole texture (for the textured materials; face-varying in a cage).
  o << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  // Faces of the cube with vertex index bits (x, y, z), counter-clockwise seen from outside.
  for (const char* f : {"1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"}) {
    std::istringstream in(f);
    o << "f";
    for (int k = 1, v; in >> v; ++k) o << " " << v << "/" << k;
    o << "\n";
  }
  return o.str();
}

fs::path assets() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("dermis_matrix_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    auto write = [&](const std::string& name, const std::string& text) { std::ofstream(d / name) << text; };
    write("box.obj", box_obj(0, 0, 0.5f));
    // An 8 x 8 checker as a binary PPM (8-bit: sRGB - Texture by default), read through
    // OpenImageIO and converted once into the texture cache of this folder.
    std::string ppm = "P6\n8 8\n255\n";
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const bool on = ((x >> 1) + (y >> 1)) & 1;
        ppm += on ? std::string("\xe0\xb0\x90") : std::string("\x40\x60\x30");
      }
    write("checker.ppm", ppm);
    write("neighbour.obj", box_obj(1.0f, 0, 0.5f));
    // Sequences over frames 1..3: the box moves right and up, one unit per frame.
    for (int f = 1; f <= 3; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "seq.%04d.obj", f);
      write(name, box_obj(0.3f * float(f - 2), 0.15f * float(f - 2), 0.5f));
    }
    return d;
  }();
  return dir;
}

// ---- the axes ----

json base_shot(const fs::path& out) {
  json s;
  s["version"] = 1;
  s["render"] = {{"resolution", {24, 16}},
                 {"spp", 4},
                 {"seed", 7},
                 {"max_depth", 3},
                 {"output", (out / "f.####.exr").string()},
                 {"aovs", {"sss", "albedo"}},
                 {"frames", {2, 2}}};
  s["camera"] = {{"fov", 35}, {"look_at", {{"eye", {0.3, 0.4, 3.5}}, {"target", {0.3, 0, 0}}}}};
  s["lights"] = json::array({json{{"name", "key"},
                                  {"type", "quad"},
                                  {"intensity", 6},
                                  {"corner", {-1, 3, -1}},
                                  {"edge_u", {2, 0, 0}},
                                  {"edge_v", {0, 0, 2}}},
                             json{{"name", "sky"}, {"type", "environment"}, {"intensity", 0.2}}});
  s["objects"] = json::array({json{{"name", "hero"}, {"mesh", (assets() / "box.obj").string()}, {"material", "hero"}}});
  return s;
}

json& hero(ShotSpec& s) { return s.shot["objects"][0]; }

std::vector<Axis> axes() {
  const std::string seq = (assets() / "seq.####.obj").string();
  auto rigid_keys = [](ShotSpec& s) {
    hero(s)["animation"] = {{"keys",
                             {json{{"frame", 1}, {"translate", {-0.4, 0, 0}}, {"rotate", {-20, 0, 1, 0}}},
                              json{{"frame", 3}, {"translate", {0.4, 0.2, 0}}, {"rotate", {20, 0, 1, 0}}}}}};
    hero(s)["motion_samples"] = 3;
  };
  auto cage = [](ShotSpec& s) { hero(s)["subdiv"] = {{"scheme", "catmull-clark"}, {"level", 2}}; };
  Axis motion{"motion",
              {{"static", [](ShotSpec&) {}},
               {"rigid_keys", rigid_keys},
               {"mesh_sequence", [seq](ShotSpec& s) { hero(s)["mesh"] = seq; }},
               {"cage_sequence",
                [seq, cage](ShotSpec& s) {
                  hero(s)["mesh"] = seq;
                  cage(s);
                }},
               {"rigid_cage", [rigid_keys, cage](ShotSpec& s) {
                  rigid_keys(s);
                  cage(s);
                }}}};
  Axis shutter{"shutter", {{"closed", [](ShotSpec&) {}}, {"open", [](ShotSpec& s) {
                                                            s.shot["camera"]["shutter"] = {-0.25, 0.25};
                                                          }}}};
  // The textured variants: an image albedo (probe hits read it at their own UVs, blurred
  // with albedo_blur), a bump map and (subsurface) a coat roughness from the same image, at
  // every motion.
  const json texture = {{"texture", (assets() / "checker.ppm").string()}, {"wrap", "periodic"}};
  auto subsurface = [texture](bool coat) {
    return [coat, texture](ShotSpec& s) {
      json m = {{"type", "subsurface"},
                {"albedo", {0.8, 0.5, 0.4}},
                {"radius", {0.3, 0.15, 0.08}},
                {"profile", "burley"},
                {"sss_set", "asset"}};
      if (coat) {
        m["coat"] = {{"roughness", texture}};
        m["albedo"] = texture;
        m["albedo_blur"] = 0.5;
        m["bump"] = texture;
        m["bump_scale"] = 0.01;
      }
      s.shot["materials"]["hero"] = m;
      s.subsurface = true;
    };
  };
  Axis material{"material",
                {{"diffuse",
                  [](ShotSpec& s) {
                    s.shot["materials"]["hero"] = {{"type", "diffuse"}};
                  }},
                 {"coated_diffuse_textured",
                  [texture](ShotSpec& s) {
                    s.shot["materials"]["hero"] = {
                        {"type", "coated_diffuse"}, {"albedo", texture}, {"bump", texture}, {"bump_scale", 0.01}};
                  }},
                 {"subsurface", subsurface(false)},
                 {"subsurface_coat_textured", subsurface(true)}}};
  // A still object touching the hero, with a material of the hero's subsurface set when the
  // hero's is subsurface: probes from the moving hero land on it at the ray's time.
  Axis neighbour{"neighbour", {{"none", [](ShotSpec&) {}}, {"still_same_set", [](ShotSpec& s) {
                                                              json m = s.shot["materials"]["hero"];
                                                              s.shot["materials"]["neighbour"] = m;
                                                              s.shot["objects"].push_back(
                                                                  {{"name", "neighbour"},
                                                                   {"mesh", (assets() / "neighbour.obj").string()},
                                                                   {"material", "neighbour"}});
                                                            }}}};
  Axis threads{"threads", {{"1", [](ShotSpec& s) { s.threads = 1; }}, {"2", [](ShotSpec& s) { s.threads = 2; }}}};
  return {motion, shutter, material, neighbour, threads};
}

/// One combination: an option index per axis, and its name "motion_static__shutter_open...".
struct Combination {
  std::vector<size_t> choice;
  std::string name;
};

std::vector<Combination> all_combinations() {
  std::vector<Axis> ax = axes();
  std::vector<Combination> out;
  std::vector<size_t> idx(ax.size(), 0);
  for (;;) {
    Combination c;
    c.choice = idx;
    for (size_t a = 0; a < ax.size(); ++a) c.name += (a ? "__" : "") + ax[a].name + "_" + ax[a].options[idx[a]].name;
    out.push_back(c);
    size_t a = 0;
    while (a < ax.size() && ++idx[a] == ax[a].options.size()) idx[a++] = 0;
    if (a == ax.size()) break;
  }
  return out;
}

/// The shot of a combination; the material edit runs before the neighbour's, which copies it.
ShotSpec build(const Combination& c, const fs::path& out) {
  ShotSpec s;
  s.shot = base_shot(out);
  std::vector<Axis> ax = axes();
  // Material first: other axes may depend on it.
  for (size_t a = 0; a < ax.size(); ++a)
    if (ax[a].name == "material") ax[a].options[c.choice[a]].apply(s);
  for (size_t a = 0; a < ax.size(); ++a)
    if (ax[a].name != "material") ax[a].options[c.choice[a]].apply(s);
  return s;
}

struct RenderRun {
  int code = -1;
  std::string err;
  dermis::Image image;
};

RenderRun render(const ShotSpec& s, const fs::path& dir, int threads) {
  fs::create_directories(dir);
  fs::path shot = dir / "shot.json";
  std::ofstream(shot) << s.shot.dump(1);
  std::string cmd = "DERMIS_TEXTURE_CACHE=" + (assets() / "texture_cache").string() + " " + bin() + " render " + shot.string() + " --quiet --no-preview --threads " + std::to_string(threads) +
                    " -o " + (dir / "f.####.exr").string() + " 2>" + (dir / "err").string() + " >/dev/null";
  int st = std::system(cmd.c_str());
  RenderRun r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(dir / "err");
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  if (r.code == 0) r.image = dermis::read_image_channels((dir / "f.0002.exr").string());
  return r;
}

class FeatureMatrix : public ::testing::TestWithParam<Combination> {};

TEST_P(FeatureMatrix, RendersFiniteCoveredAndDeterministic) {
  const Combination& c = GetParam();
  fs::path dir = assets() / c.name;
  ShotSpec s = build(c, dir);
  RenderRun r = render(s, dir / "a", s.threads);
  ASSERT_EQ(r.code, 0) << r.err;
  const dermis::Image& img = r.image;
  int A = img.channel_index("A"), sss = img.channel_index("sss.R");
  ASSERT_GE(A, 0);
  ASSERT_GE(sss, 0);
  size_t covered = 0, sss_lit = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_TRUE(std::isfinite(img.pixels[i])) << "value " << i;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float* p = img.pixel(x, y);
      if (p[A] > 0) ++covered;
      if (p[A] > 0 && p[sss] + p[sss + 1] + p[sss + 2] > 0) ++sss_lit;
    }
  // The box spans about a third of the frame's height (its limit surface a little less).
  EXPECT_GT(covered, size_t(img.width * img.height / 20)) << "the object covers too few pixels";
  if (s.subsurface)
    EXPECT_GT(sss_lit, covered / 2) << "the sss AOV is zero on most of the object";
  else
    EXPECT_EQ(sss_lit, 0u) << "a BSDF material wrote the sss AOV";
  if (s.threads > 1) {
    RenderRun one = render(s, dir / "one_thread", 1);
    ASSERT_EQ(one.code, 0) << one.err;
    ASSERT_EQ(one.image.pixels.size(), img.pixels.size());
    EXPECT_EQ(std::memcmp(one.image.pixels.data(), img.pixels.data(), img.pixels.size() * sizeof(float)), 0)
        << "1 and " << s.threads << " threads differ";
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(AllCombinations, FeatureMatrix, ::testing::ValuesIn(all_combinations()),
                         [](const ::testing::TestParamInfo<Combination>& info) { return info.param.name; });

TEST(FeatureMatrixAxes, EveryOptionOfEveryAxisIsCombinedWithEveryOther) {
  std::vector<Axis> ax = axes();
  size_t expected = 1;
  for (const Axis& a : ax) expected *= a.options.size();
  std::vector<Combination> all = all_combinations();
  EXPECT_EQ(all.size(), expected);
  // Names are unique, so that no combination hides another.
  std::vector<std::string> names;
  for (const auto& c : all) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

}  // namespace
