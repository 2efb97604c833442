// `dermis seams` both ways: a sphere split into two meshes (its painted UDIM albedo cut at
// the split too) is seamless when the halves share a subsurface set and shows its seam when
// they do not; the same for a cube split into six one-face meshes. Plus the seam finder on
// its own (which edges, which lengths) and the command's exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "src/tools/seams.h"

namespace fs = std::filesystem;

namespace dermis {
namespace {

constexpr double kPi = 3.14159265358979323846;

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

/// A scratch folder per test, removed afterwards.
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("dermis_seams_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  // why: DERMIS_KEEP_SCRATCH=1 keeps the scenes and overlays for a look.
  ~Scratch() {
    if (!std::getenv("DERMIS_KEEP_SCRATCH")) fs::remove_all(dir);
  }
};

CliResult run(const std::string& args, const fs::path& dir) {
  const char* b = std::getenv("DERMIS_BIN");
  const std::string bin = std::string(b ? b : "build/bin") + "/dermis";
  // why: converted textures go to the test's own cache, never the user's.
  const std::string cmd = "DERMIS_TEXTURE_CACHE=" + (dir / "cache").string() + " " + bin + " " + args + " >" +
                          (dir / "stdout").string() + " 2>" + (dir / "stderr").string() + " </dev/null";
  const int st = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

/// One row of the seams table.
struct Row {
  std::string objects, verdict;
  double z = 0, contrast = 0;
  bool measured = false;
};

/// Parses the table rows (the columns from the right: length, view px, contrast, z, verdict).
std::vector<Row> rows_of(const std::string& out) {
  std::vector<Row> rows;
  std::istringstream in(out);
  std::string line;
  bool table = false;
  while (std::getline(in, line)) {
    if (line.rfind("seam ", 0) == 0 && line.find("verdict") != std::string::npos) {
      table = true;
      continue;
    }
    if (!table) continue;
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    // A row: "N  a | b  set ... verdict"; the summary line after the table is not one.
    if (tok.size() < 9 || tok[0].find_first_not_of("0123456789") != std::string::npos || tok[2] != "|") {
      table = false;
      continue;
    }
    Row r;
    r.verdict = tok.back();
    const std::string z = tok[tok.size() - 2], c = tok[tok.size() - 3];
    r.measured = z != "-";
    if (r.measured) {
      r.z = std::stod(z);
      r.contrast = std::stod(c.substr(0, c.size() - 1));
    }
    r.objects = tok[1] + " " + tok[2] + " " + tok[3];
    rows.push_back(r);
  }
  return rows;
}

// --- scene writing --------------------------------------------------------------------

struct Obj {
  std::vector<std::array<double, 3>> v, vn;
  std::vector<std::array<double, 2>> vt;
  std::vector<std::array<int, 9>> f;  // triangles: v/vt/vn per corner (1-based)
  void write(const fs::path& p) const {
    std::ofstream o(p);
    o.precision(9);
    for (auto& x : v) o << "v " << x[0] << " " << x[1] << " " << x[2] << "\n";
    for (auto& x : vt) o << "vt " << x[0] << " " << x[1] << "\n";
    for (auto& x : vn) o << "vn " << x[0] << " " << x[1] << " " << x[2] << "\n";
    for (auto& t : f)
      o << "f " << t[0] << "/" << t[1] << "/" << t[2] << " " << t[3] << "/" << t[4] << "/" << t[5] << " " << t[6] << "/"
        << t[7] << "/" << t[8] << "\n";
  }
};

/// The point of the unit sphere at longitude `lon` and latitude `lat` (from the equator).
std::array<double, 3> sphere_point(double lon, double lat) {
  return {std::cos(lat) * std::sin(lon), std::sin(lat), std::cos(lat) * std::cos(lon)};
}

/// The latitude rows [row0, row1) of a UV sphere (rows of nlat from the south pole), with
/// the UDIM layout cut at the equator: the northern hemisphere in tile 1001, the southern
/// in 1002. Positions are computed from the same (lon, lat) grid on both sides of a cut.
Obj sphere_rows(int nlon, int nlat, int row0, int row1) {
  Obj m;
  auto vid = [&](int i, int j) {  // j in [row0, row1]
    return (j - row0) * (nlon + 1) + i + 1;
  };
  for (int j = row0; j <= row1; ++j)
    for (int i = 0; i <= nlon; ++i) {
      const double lon = 2 * kPi * double(i % nlon) / nlon, lat = -kPi / 2 + kPi * double(j) / nlat;
      m.v.push_back(sphere_point(lon, lat));
      m.vn.push_back(sphere_point(lon, lat));
    }
  // UVs per hemisphere: both tiles hold v = 0 .. 1 from the pole (or equator) up.
  auto uv_id = [&](int i, int j, bool north) {
    const int half = nlat / 2;
    const int jj = north ? j - half : j;  // rows within the hemisphere, 0 .. half
    return (north ? 0 : (half + 1) * (nlon + 1)) + jj * (nlon + 1) + i + 1;
  };
  const int half = nlat / 2;
  for (int hemi = 0; hemi < 2; ++hemi)
    for (int jj = 0; jj <= half; ++jj)
      for (int i = 0; i <= nlon; ++i) {
        const bool north = hemi == 0;
        m.vt.push_back({double(i) / nlon + (north ? 0.0 : 1.0), double(jj) / half});
      }
  for (int j = row0; j < row1; ++j)
    for (int i = 0; i < nlon; ++i) {
      const bool north = j >= half;
      const int a = vid(i, j), b = vid(i + 1, j), c = vid(i + 1, j + 1), d = vid(i, j + 1);
      const int ta = uv_id(i, j, north), tb = uv_id(i + 1, j, north), tc = uv_id(i + 1, j + 1, north),
                td = uv_id(i, j + 1, north);
      m.f.push_back({a, ta, a, b, tb, b, c, tc, c});
      m.f.push_back({a, ta, a, c, tc, c, d, td, d});
    }
  return m;
}

/// The albedo painted on the sphere, a smooth function of the 3D point (so that the two
/// UV islands agree where they meet).
std::array<float, 3> paint(const std::array<double, 3>& p) {
  const double s = 0.5 + 0.5 * std::sin(4 * p[0] + 1) * std::sin(3 * p[1] + 0.5) * std::sin(4 * p[2] + 2);
  return {float(0.85 - 0.25 * s), float(0.55 - 0.25 * s), float(0.45 - 0.2 * s)};
}

/// UDIM tile of one hemisphere, painted from the 3D point of each texel's centre.
void write_tile(const fs::path& p, bool north, int w, int h) {
  std::vector<float> px(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5) / w, v = 1.0 - (y + 0.5) / h;  // row 0 is v = 1
      const double lat = north ? v * kPi / 2 : -kPi / 2 + v * kPi / 2;
      const auto c = paint(sphere_point(2 * kPi * u, lat));
      for (int k = 0; k < 3; ++k) px[(size_t(y) * w + x) * 3 + k] = c[size_t(k)];
    }
  auto out = OIIO::ImageOutput::create(p.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(p.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

std::string skin(const std::string& set, const std::string& albedo) {
  return R"({"type": "subsurface", "albedo": )" + albedo +
         R"(, "radius": [0.25, 0.12, 0.06], "ior": 1.4, "sss_set": ")" + set + R"("})";
}

const char* const kLights = R"([
    {"type": "sphere", "center": [2.5, 3, 4], "radius": 0.6, "intensity": 10},
    {"type": "environment", "intensity": 0.35}])";

std::string shot_text(const std::string& materials, const std::string& objects, const std::string& eye,
                      const std::string& lights = kLights) {
  return R"({"version": 1,
  "render": {"resolution": [96, 96], "spp": 24, "seed": 3, "output": "out/f.####.exr"},
  "camera": {"fov": 34, "look_at": {"eye": )" +
         eye + R"(, "target": [0, 0, 0], "up": [0, 1, 0]}},
  "lights": )" +
         lights + R"(,
  "materials": {)" +
         materials + R"(},
  "objects": [)" +
         objects + "]}";
}

/// The sphere split at the equator into two meshes, with halves in sets `north_set` and
/// `south_set`; also the sphere as one mesh with the same UVs.
fs::path write_sphere_shot(const fs::path& dir, const std::string& north_set, const std::string& south_set,
                           bool one_mesh = false) {
  const int nlon = 64, nlat = 32;
  if (one_mesh)
    sphere_rows(nlon, nlat, 0, nlat).write(dir / "sphere.obj");
  else {
    sphere_rows(nlon, nlat, nlat / 2, nlat).write(dir / "north.obj");
    sphere_rows(nlon, nlat, 0, nlat / 2).write(dir / "south.obj");
  }
  write_tile(dir / "paint.1001.png", true, 128, 64);
  write_tile(dir / "paint.1002.png", false, 128, 64);
  const std::string tex = R"({"texture": "paint.<UDIM>.png"})";
  std::string materials = "\"north\": " + skin(north_set, tex) + ", \"south\": " + skin(south_set, tex);
  std::string objects = one_mesh ? R"({"name": "sphere", "mesh": "sphere.obj", "material": "north"})"
                                 : R"({"name": "north", "mesh": "north.obj", "material": "north"},
                    {"name": "south", "mesh": "south.obj", "material": "south"})";
  const fs::path shot = dir / "shot.json";
  std::ofstream(shot) << shot_text(materials, objects, "[0, 1.2, 4.2]");
  return shot;
}

TEST(Seams, SplitSphereIsSeamlessInOneSetAndShowsInTwo) {
  Scratch s("sphere");
  // One mesh: no seam at all.
  CliResult one = run("seams " + write_sphere_shot(s.dir, "skin", "skin", true).string() + " --quiet", s.dir);
  EXPECT_EQ(one.code, 0) << one.out << one.err;
  EXPECT_NE(one.out.find("0 seams"), std::string::npos) << one.out;

  // Two halves, one set: seamless.
  fs::remove(s.dir / "sphere.obj");
  CliResult joined = run("seams " + write_sphere_shot(s.dir, "skin", "skin").string() + " --quiet", s.dir);
  EXPECT_EQ(joined.code, 0) << joined.out << joined.err;
  std::vector<Row> rj = rows_of(joined.out);
  ASSERT_EQ(rj.size(), 1u) << joined.out;
  EXPECT_TRUE(rj[0].measured) << joined.out;
  EXPECT_LT(std::abs(rj[0].z), 4) << joined.out;
  EXPECT_EQ(rj[0].verdict, "seamless");
  EXPECT_TRUE(fs::exists(s.dir / "out" / "f.0001.seams.png"));

  // Two halves, two sets: the probes stop at the cut and the seam shows.
  CliResult split = run("seams " + write_sphere_shot(s.dir, "north", "south").string() + " --quiet", s.dir);
  EXPECT_EQ(split.code, 3) << split.out << split.err;
  std::vector<Row> rs = rows_of(split.out);
  ASSERT_EQ(rs.size(), 1u) << split.out;
  EXPECT_GT(std::abs(rs[0].z), 6) << split.out;
  EXPECT_LT(rs[0].contrast, 0) << split.out;  // light lost at the cut: darker
  EXPECT_EQ(rs[0].verdict, "VISIBLE");
  std::cout << "sphere, one set:\n" << joined.out << "sphere, two sets:\n" << split.out;
}

/// Every channel of an EXR's pixels, as floats.
std::vector<float> exr_pixels(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return {};
  return px;
}

TEST(Seams, HalvesOfOneSetRenderTheWeldedSpherePixelForPixel) {
  // Blurring across the meshes of a set, exactly: the sphere cut at its equator into two
  // meshes of one set renders the same pixels, bit for bit, as the same surface welded into
  // one mesh with the same (cut) UVs, with a painted albedo blurred through the probes and
  // a bump. A probe crosses the cut as if it were not there. (The figures of `dermis seams`
  // on a joined cut are therefore the picture's, never the cut's.) The halves in two sets,
  // the control, do not render so.
  Scratch s("welded");
  auto material = [](const std::string& set) {
    return R"({"type": "subsurface", "albedo": {"texture": "paint.<UDIM>.png"}, "albedo_blur": 0.5,
            "bump": {"texture": "paint.<UDIM>.png"}, "bump_scale": 0.004, "radius": [0.25, 0.12, 0.06],
            "ior": 1.4, "coat": {"roughness": 0.3}, "sss_set": ")" +
           set + "\"}";
  };
  struct Variant {
    bool one_mesh;
    std::string north_set, south_set;
  };
  const Variant variants[3] = {{true, "skin", "skin"}, {false, "skin", "skin"}, {false, "north", "south"}};
  std::vector<float> images[3];
  for (int k = 0; k < 3; ++k) {
    const Variant& v = variants[k];
    for (const char* f : {"north.obj", "south.obj", "sphere.obj"}) fs::remove(s.dir / f);
    write_sphere_shot(s.dir, v.north_set, v.south_set, v.one_mesh);  // meshes and paint
    const std::string objects = v.one_mesh ? R"({"name": "sphere", "mesh": "sphere.obj", "material": "north"})"
                                           : R"({"name": "north", "mesh": "north.obj", "material": "north"},
                    {"name": "south", "mesh": "south.obj", "material": "south"})";
    std::ofstream(s.dir / "shot.json") << shot_text(
        "\"north\": " + material(v.north_set) + ", \"south\": " + material(v.south_set), objects, "[0, 1.2, 4.2]");
    const std::string out = (s.dir / "out" / ("r" + std::to_string(k) + ".####.exr")).string();
    CliResult r = run("render " + (s.dir / "shot.json").string() + " --spp 16 --quiet --no-preview -o " + out, s.dir);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    images[k] = exr_pixels(s.dir / "out" / ("r" + std::to_string(k) + ".0001.exr"));
    ASSERT_FALSE(images[k].empty());
  }
  auto differing = [&](int a, int b) {
    size_t n = 0;
    for (size_t i = 0; i < images[a].size(); ++i) n += images[a][i] != images[b][i] ? 1 : 0;
    return n;
  };
  ASSERT_EQ(images[0].size(), images[1].size());
  ASSERT_EQ(images[0].size(), images[2].size());
  double lit = 0;
  for (float x : images[0]) lit += x;
  EXPECT_GT(lit, 0);
  EXPECT_EQ(differing(0, 1), 0u);
  EXPECT_GT(differing(0, 2), images[0].size() / 20);
}

/// The six faces of the cube [-0.6, 0.6]^3, one mesh each, as grids of n x n quads with
/// their own [0, 1]^2 UVs.
void write_cube_faces(const fs::path& dir, int n) {
  const double h = 0.6;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const double sign = face % 2 ? -1 : 1;
    Obj m;
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    std::array<double, 3> nrm{0, 0, 0};
    nrm[size_t(axis)] = sign;
    m.vn.push_back(nrm);
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        std::array<double, 3> p{};
        p[size_t(axis)] = sign * h;
        p[size_t(a1)] = -h + 2 * h * i / n;
        p[size_t(a2)] = -h + 2 * h * j / n;
        m.v.push_back(p);
        m.vt.push_back({double(i) / n, double(j) / n});
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
        // why: wind every face outward (the +axis faces by a1 x a2, the others reversed).
        if (sign < 0) std::swap(b, d);
        m.f.push_back({a, a, 1, b, b, 1, c, c, 1});
        m.f.push_back({a, a, 1, c, c, 1, d, d, 1});
      }
    m.write(dir / ("face" + std::to_string(face) + ".obj"));
  }
}

fs::path write_cube_shot(const fs::path& dir, bool one_set) {
  write_cube_faces(dir, 12);
  std::string materials, objects;
  for (int f = 0; f < 6; ++f) {
    std::string name = "f";
    name += std::to_string(f);
    if (f) materials += ", ";
    materials += "\"" + name + "\": " + skin(one_set ? "cube" : name, "[0.8, 0.6, 0.5]");
    objects += std::string(f ? ", " : "") + R"({"name": ")" + name + R"(", "mesh": "face)" + std::to_string(f) +
               R"(.obj", "material": ")" + name + "\"}";
  }
  const fs::path shot = dir / "shot.json";
  std::ofstream(shot) << shot_text(materials, objects, "[2.6, 2.2, 3.4]");
  return shot;
}

TEST(Seams, CubeOfSixFacesBothWays) {
  Scratch s("cube");
  CliResult joined = run("seams " + write_cube_shot(s.dir, true).string() + " --quiet", s.dir);
  std::vector<Row> rj = rows_of(joined.out);
  EXPECT_EQ(rj.size(), 12u) << joined.out;  // every edge of the cube
  int measured = 0;
  for (const Row& r : rj) {
    if (!r.measured) continue;
    ++measured;
    EXPECT_LT(std::abs(r.z), 4) << joined.out;
  }
  EXPECT_EQ(measured, 3) << joined.out;  // the edges between the three faces in view
  EXPECT_EQ(joined.code, 0) << joined.out << joined.err;

  // why 48 spp: the power asked of the split cube (|z| > 6 on every seam in view) had a thin
  // margin at the shot's 24 (z -4.7 to -12 over seeds 3-6 with spread channel weights).
  CliResult split = run("seams " + write_cube_shot(s.dir, false).string() + " --spp 48 --quiet", s.dir);
  EXPECT_EQ(split.code, 3) << split.out << split.err;
  std::vector<Row> rs = rows_of(split.out);
  ASSERT_EQ(rs.size(), 12u) << split.out;
  int visible = 0;
  for (const Row& r : rs)
    if (r.measured) {
      EXPECT_GT(std::abs(r.z), 6) << split.out;
      visible += r.verdict == "VISIBLE";
    }
  EXPECT_EQ(visible, 3) << split.out;
  std::cout << "cube, one set:\n" << joined.out << "cube, six sets:\n" << split.out;
}

/// A cylinder of radius 0.6 along x (length 2.4, open), cut into two meshes along its top
/// line (the crest, lit from above and seen from above) and its bottom line: the front half
/// (the angle from the top 0 .. pi toward +z) and the back half (pi .. 2 pi).
void write_cylinder_halves(const fs::path& dir, int nx, int nt) {
  const double r = 0.6, len = 2.4;
  for (int half = 0; half < 2; ++half) {
    Obj m;
    for (int j = 0; j <= nt; ++j)
      for (int i = 0; i <= nx; ++i) {
        // why: the same angles on both halves where they meet (0 and pi, 2 pi = 0).
        const double t = kPi * (half + double(j) / nt);
        const double x = -len / 2 + len * i / nx;
        m.v.push_back({x, r * std::cos(t), r * std::sin(t)});
        m.vn.push_back({0, std::cos(t), std::sin(t)});
        m.vt.push_back({double(i) / nx, double(j) / nt});
      }
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = j * (nx + 1) + i + 1, b = a + 1, c = a + nx + 2, d = a + nx + 1;
        // why: outward winding (x cross the direction of increasing angle is outward).
        m.f.push_back({a, a, a, d, d, d, c, c, c});
        m.f.push_back({a, a, a, c, c, c, b, b, b});
      }
    m.write(dir / (half ? "back.obj" : "front.obj"));
  }
}

fs::path write_cylinder_shot(const fs::path& dir, bool one_set) {
  write_cylinder_halves(dir, 24, 48);
  const std::string materials = "\"front\": " + skin(one_set ? "skin" : "front", "[0.8, 0.6, 0.5]") +
                                ", \"back\": " + skin(one_set ? "skin" : "back", "[0.8, 0.6, 0.5]");
  const std::string objects = R"({"name": "front", "mesh": "front.obj", "material": "front"},
                    {"name": "back", "mesh": "back.obj", "material": "back"})";
  const fs::path shot = dir / "shot.json";
  // why: the key light above the crest (in the plane through the axis and the crest, out of
  // frame), so that the cut runs along the brightest line
  // and the shading falls off on both sides of it (a dim environment fills the silhouettes).
  std::ofstream(shot) << shot_text(materials, objects, "[0.4, 3.6, 0.6]", R"([
    {"type": "sphere", "center": [2.4, 2.6, 0], "radius": 0.5, "intensity": 24},
    {"type": "environment", "intensity": 0.15}])");
  return shot;
}

TEST(Seams, CurvedCrestCutIsSeamlessInOneSetAndShowsInTwo) {
  // The lit crest of a cylinder, its brightest line, is the cut: the shading curves strongly
  // across it (the synthetic crest of SeamContrast.ShadingThatCurvesAcrossTheCutIsNoSeam,
  // rendered). One set: the fit absorbs the curvature; two sets: the dip at the cut shows.
  Scratch s("cylinder");
  // why 64 spp: enough that the curvature would be significant for a fit without it.
  CliResult joined = run("seams " + write_cylinder_shot(s.dir, true).string() + " --spp 64 --quiet", s.dir);
  EXPECT_EQ(joined.code, 0) << joined.out << joined.err;
  std::vector<Row> rj = rows_of(joined.out);
  ASSERT_EQ(rj.size(), 1u) << joined.out;  // the top and bottom lines: one pair of objects
  ASSERT_TRUE(rj[0].measured) << joined.out;
  EXPECT_LT(std::abs(rj[0].z), 4) << joined.out;
  EXPECT_EQ(rj[0].verdict, "seamless");

  CliResult split = run("seams " + write_cylinder_shot(s.dir, false).string() + " --spp 64 --quiet", s.dir);
  EXPECT_EQ(split.code, 3) << split.out << split.err;
  std::vector<Row> rs = rows_of(split.out);
  ASSERT_EQ(rs.size(), 1u) << split.out;
  EXPECT_GT(std::abs(rs[0].z), 6) << split.out;
  EXPECT_LT(rs[0].contrast, 0) << split.out;
  EXPECT_EQ(rs[0].verdict, "VISIBLE");
  std::cout << "cylinder crest, one set:\n" << joined.out << "cylinder crest, two sets:\n" << split.out;
}

TEST(Seams, FinderMatchesSharedBoundariesOnly) {
  // Two unit squares side by side (shared edge x = 1), a third touching only at a corner,
  // and a fourth overlapping the second's right edge over half its length.
  auto square = [](double x0, double y0, double w, double hgt) {
    SeamMesh m;
    m.positions = {{float(x0), float(y0), 0},
                   {float(x0 + w), float(y0), 0},
                   {float(x0 + w), float(y0 + hgt), 0},
                   {float(x0), float(y0 + hgt), 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
  };
  std::vector<SeamMesh> meshes = {square(0, 0, 1, 1), square(1, 0, 1, 1), square(-1, -1, 1, 1)};
  // The second square again, with its right edge diced into two and split vertices inside.
  SeamMesh d;
  d.positions = {{2, 0, 0}, {3, 0, 0}, {3, 1, 0}, {2, 1, 0}, {2, 0.5f, 0}, {2, 0.5f, 0}};
  d.indices = {0, 1, 4, 1, 2, 5, 2, 3, 5};
  meshes.push_back(d);
  std::vector<Seam> seams = find_seams(meshes, 1e-5);
  ASSERT_EQ(seams.size(), 2u);
  EXPECT_EQ(seams[0].a, 0u);
  EXPECT_EQ(seams[0].b, 1u);
  EXPECT_NEAR(seams[0].length, 1.0, 1e-6);
  EXPECT_EQ(seams[1].a, 1u);
  EXPECT_EQ(seams[1].b, 3u);
  EXPECT_NEAR(seams[1].length, 1.0, 1e-6);  // the whole edge: both halves of 3's diced edge lie on it
  // Beyond the tolerance nothing matches.
  meshes[1] = square(1.001, 0, 1, 1);
  EXPECT_EQ(find_seams(meshes, 1e-5).size(), 0u);
  EXPECT_EQ(find_seams(meshes, 2e-3).size(), 2u);  // a looser tolerance finds both again
}

// --- the contrast statistic on synthetic renders ---------------------------------------

/// Two independent "renders" of a W x W frame with a vertical seam at x = W / 2 between
/// object 0 (left) and 1 (right): luminance profile(s) (s the signed distance in pixels of
/// the pixel centre, negative on the left) plus Gaussian noise of `sigma` per render.
struct SyntheticFrame {
  int w = 128;
  Seam seam;
  std::vector<Vec2> points;
  std::vector<int> ids;
  Image first, second;
  /// `rare` > 0: instead of Gaussian noise, each render's pixel is profile(s) times the mean
  /// of `samples` draws that are 1 - rare * big + big with probability `rare` and
  /// 1 - rare * big otherwise (mean 1): the heavy-tailed noise of subsurface light that a
  /// few probes bring from a lit side.
  SyntheticFrame(const std::function<double(double)>& profile, double sigma, uint64_t seed = 7, double rare = 0,
                 double big = 0, int samples = 0) {
    seam.a = 0;
    seam.b = 1;
    first = Image(w, w, {"R", "G", "B"});
    second = first;
    ids.assign(size_t(w) * w, 0);
    for (float y = 0; y < float(w); y += 0.5f) points.push_back({float(w) / 2, y});
    uint64_t st = seed;
    auto uniform = [&] {  // splitmix64: the same noise on every platform
      st += 0x9e3779b97f4a7c15ULL;
      uint64_t z = st;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return (double((z ^ (z >> 31)) >> 11) + 0.5) / 9007199254740992.0;
    };
    auto gauss = [&] { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * kPi * uniform()); };
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const double s = x + 0.5 - w / 2.0;
        ids[size_t(y) * w + x] = s < 0 ? 0 : 1;
        auto noisy = [&] {
          if (!(rare > 0)) return float(profile(s) + sigma * gauss());
          double sum = 0;
          for (int k = 0; k < samples; ++k) sum += (1 - rare * big) + (uniform() < rare ? big : 0.0);
          return float(profile(s) * sum / samples);
        };
        const float l1 = noisy(), l2 = noisy();
        for (int k = 0; k < 3; ++k) first.pixel(x, y)[k] = l1, second.pixel(x, y)[k] = l2;
      }
  }
  SeamContrast contrast() const { return seam_contrast(seam, points, ids, first, second); }
  /// The statistic `dermis seams` used before the fit (seam band within 2 px against the
  /// bands 4..8 px off it, per side): what the cases below are hard for.
  std::pair<double, double> band_contrast() const {
    double sum[2][2] = {}, vs[2][2] = {}, n[2][2] = {};
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const double s = x + 0.5 - w / 2.0, d = std::abs(s);
        const int side = s < 0 ? 0 : 1, b = d < 2 ? 0 : d >= 4 && d < 8 ? 1 : -1;
        if (b < 0) continue;
        const double y1 = first.pixel(x, y)[1], y2 = second.pixel(x, y)[1];
        sum[side][b] += 0.5 * (y1 + y2);
        vs[side][b] += 0.25 * (y1 - y2) * (y1 - y2);
        n[side][b] += 1;
      }
    double c = 0, v = 0, ref = 0;
    for (int sd = 0; sd < 2; ++sd) {
      c += 0.5 * (sum[sd][0] / n[sd][0] - sum[sd][1] / n[sd][1]);
      v += 0.25 * (vs[sd][0] / (n[sd][0] * n[sd][0]) + vs[sd][1] / (n[sd][1] * n[sd][1]));
      ref += 0.5 * sum[sd][1] / n[sd][1];
    }
    return {c / ref, c / std::sqrt(v)};
  }
};

TEST(SeamContrast, ShadingThatCurvesAcrossTheCutIsNoSeam) {
  // A surface lit most at the cut (a crest along it, as under the nose and above the chin
  // of examples/06_painted_head): cos(s / 18 px), plus a 10 % colour step between the
  // objects and a gradient. The noise (4 % per render, about what 64 spp leave on the
  // example) makes the curvature very significant for the band statistic.
  SyntheticFrame f([](double s) { return (s < 0 ? 0.5 : 0.45) * std::cos(s / 18.0) * (1 + 0.004 * s); }, 0.02);
  const auto [band_rel, band_z] = f.band_contrast();
  EXPECT_GT(band_rel, 0.01);  // the premise: the band statistic calls this a bright seam
  EXPECT_GT(band_z, 10);
  const SeamContrast c = f.contrast();
  ASSERT_TRUE(c.measurable);
  EXPECT_LT(std::abs(c.z), 4) << c.relative << " " << c.z;
  EXPECT_LT(std::abs(c.relative), 0.005) << c.relative;
  std::cout << "crest: band statistic " << 100 * band_rel << "% z " << band_z << "; fit " << 100 * c.relative
            << "% z " << c.z << "\n";
}

TEST(SeamContrast, NarrowDarkLineAtTheCutIsFound) {
  // The same crest with the light a split set loses at the cut: -20 % at the cut, falling
  // off over 1.5 px (the blue and green mean free paths of the example in pixels).
  auto crest = [](double s) { return (s < 0 ? 0.5 : 0.45) * std::cos(s / 18.0) * (1 + 0.004 * s); };
  SyntheticFrame f([&](double s) { return crest(s) * (1 - 0.2 * std::exp(-std::abs(s) / 1.5)); }, 0.02);
  const SeamContrast c = f.contrast();
  ASSERT_TRUE(c.measurable);
  EXPECT_LT(c.z, -6) << c.relative << " " << c.z;
  EXPECT_LT(c.relative, -0.05) << c.relative;
  // A faint line (3 % deep, 1 px) is found as well: the fit does not swallow a line.
  SyntheticFrame faint([&](double s) { return crest(s) * (1 - 0.03 * std::exp(-std::abs(s) / 1.0)); }, 0.006);
  const SeamContrast cf = faint.contrast();
  EXPECT_LT(cf.z, -4) << cf.relative << " " << cf.z;
  EXPECT_LT(cf.relative, -0.005) << cf.relative;
  std::cout << "dark line: " << 100 * c.relative << "% z " << c.z << "; faint: " << 100 * cf.relative << "% z "
            << cf.z << "\n";
}

TEST(SeamContrast, StandardErrorMatchesTheScatter) {
  // Pure noise on a curved profile: over independent noise seeds the z-scores have unit
  // spread and no offset (the error propagation through the fit is right).
  double sum = 0, sum2 = 0;
  const int n = 40;
  for (int k = 0; k < n; ++k) {
    SyntheticFrame f([](double s) { return 0.4 * std::cos(s / 15.0); }, 0.02, 100 + uint64_t(k));
    const double z = f.contrast().z;
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.6) << mean;  // 3.8 standard errors of the mean of 40
  EXPECT_GT(sd, 0.7) << sd;
  EXPECT_LT(sd, 1.35) << sd;
  std::cout << "z over " << n << " noise seeds: mean " << mean << " sd " << sd << "\n";
}

TEST(SeamContrast, StandardErrorMatchesTheScatterOfHeavyTailedNoise) {
  // Subsurface noise is heavy-tailed: a pixel's value rests on the few samples whose probes
  // found a lit side. Each render's pixel here is the mean of 64 samples of which 1 in 500
  // carries 300 times the mean (most pixels take none): the two renders' variance estimate
  // of a pixel is then mostly 0 and rarely huge, and the z-scores must still have unit
  // spread.
  double sum = 0, sum2 = 0;
  const int n = 40;
  for (int k = 0; k < n; ++k) {
    SyntheticFrame f([](double s) { return 0.4 * std::cos(s / 15.0); }, 0, 300 + uint64_t(k), 0.002, 300, 64);
    const SeamContrast c = f.contrast();
    ASSERT_TRUE(c.measurable);
    sum += c.z;
    sum2 += c.z * c.z;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.6) << mean;
  EXPECT_GT(sd, 0.7) << sd;
  EXPECT_LT(sd, 1.35) << sd;
  std::cout << "heavy-tailed noise, z over " << n << " seeds: mean " << mean << " sd " << sd << "\n";
}

TEST(Seams, BadInputExitsTwo) {
  Scratch s("bad");
  EXPECT_EQ(run("seams", s.dir).code, 2);
  EXPECT_EQ(run("seams " + (s.dir / "missing.json").string(), s.dir).code, 2);
  const fs::path shot = write_sphere_shot(s.dir, "skin", "skin");
  CliResult r = run("seams " + shot.string() + " --z -1", s.dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--z"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dermis
