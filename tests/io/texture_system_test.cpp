// The OpenImageIO TextureSystem adapter: lookups against OIIO called directly, the UV
// convention, UDIM tiles, wrap modes, the conversion cache (once per content), colour spaces
// converted exactly as OpenColorIO says, errors naming the texture's key, lookup counts.
#include "src/io/texture_system.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/half.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <cstring>
#include <thread>

#include "src/core/error.h"
#include "src/io/color.h"
#include "src/io/texture_tiles.h"
#include "tests/io/io_test_util.h"

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace dermis {
namespace {

using test::TempDir;

/// Writes `px` (w x h x nch floats, row 0 at the top) as `path` in `type` (scanline).
void write_image(const std::string& path, int w, int h, int nch, const std::vector<float>& px,
                 OIIO::TypeDesc type = OIIO::TypeDesc::UINT8) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, nch, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

/// Writes a tiled MIP-mapped texture straight through OIIO's make_texture (the .tx a
/// pipeline would hand over).
void write_tx(const std::string& path, int w, int h, int nch, const std::vector<float>& px,
              OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT) {
  OIIO::ImageSpec spec(w, h, nch, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf buf(spec, const_cast<float*>(px.data()));
  OIIO::ImageSpec config;
  config.format = type;
  config.attribute("maketx:fileformatname", "tiff");
  ASSERT_TRUE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, path, config))
      << OIIO::geterror();
}

/// A smooth colourful pattern with detail at every scale.
std::vector<float> pattern(int w, int h) {
  std::vector<float> px(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = &px[(size_t(y) * w + x) * 3];
      p[0] = 0.5f + 0.5f * std::sin(0.37f * x + 0.11f * y);
      p[1] = float((x * 7 + y * 13) % 17) / 16.0f;
      p[2] = float(y) / float(h - 1);
    }
  return px;
}

TextureSystemOptions options(const TempDir& cache) {
  TextureSystemOptions o;
  o.shot_file = "shot.json";
  o.ocio_config = bundled_ocio_config();
  o.cache_dir = cache / "cache";
  o.cache_mb = 64;
  return o;
}

TextureDesc image(const std::string& path, std::string colorspace = "", TextureWrap wrap = TextureWrap::Periodic) {
  TextureDesc d;
  d.kind = TextureDesc::Kind::Image;
  d.path = path;
  d.colorspace = std::move(colorspace);
  d.wrap = wrap;
  d.location = "/materials/skin/albedo";
  return d;
}

std::string error_of(TextureSystem& ts, const TextureDesc& d) {
  try {
    ts.open(d);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

OIIO::TextureOpt::Wrap oiio_wrap(TextureWrap w) {
  switch (w) {
    case TextureWrap::Clamp:
      return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Black:
      return OIIO::TextureOpt::WrapBlack;
    case TextureWrap::Mirror:
      return OIIO::TextureOpt::WrapMirror;
    default:
      return OIIO::TextureOpt::WrapPeriodic;
  }
}

/// OpenImageIO's own lookup of `c` in `tx` with `opt` (the documented mapping: s = u,
/// t = 1 - v, dt = -dv), by an independent system `ref`; its wrap is `w`'s. With `coarse`,
/// OIIO's one-level bilinear.
Rgb oiio_lookup(OIIO::TextureSystem* ref, const std::string& tx, TextureWrap w, const TextureContext& c,
                bool coarse = false) {
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = oiio_wrap(w);
  if (coarse) {
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    opt.mipmode = OIIO::TextureOpt::MipModeOneLevel;
  }
  float v[3] = {0, 0, 0};
  EXPECT_TRUE(ref->texture(OIIO::ustring(tx), opt, c.uv.x, 1 - c.uv.y, c.duvdx.x, -c.duvdx.y, c.duvdy.x, -c.duvdy.y,
                           3, v));
  return {v[0], v[1], v[2]};
}

/// Every MIP level of a three-channel file, as float texels (row 0 at the top).
void read_levels(const std::string& tx, std::vector<std::vector<float>>& levels,
                 std::vector<std::array<int, 2>>& sizes) {
  auto in = OIIO::ImageInput::open(tx);
  ASSERT_TRUE(in);
  for (int l = 0; in->seek_subimage(0, l); ++l) {
    const OIIO::ImageSpec& sp = in->spec();
    sizes.push_back({sp.width, sp.height});
    levels.emplace_back(size_t(sp.width) * sp.height * 3);
    ASSERT_TRUE(in->read_image(0, l, 0, 3, OIIO::TypeDesc::FLOAT, levels.back().data()));
  }
}

/// The pattern (w x h texels) as a .tx in a temporary folder, its MIP levels' texels, the
/// system under test, and an independent OIIO system to compare with (the documented
/// mapping: s = u, t = 1 - v, dt = -dv; oiio_lookup).
struct PatternTexture {
  TempDir dir;
  std::string tx;
  TextureSystem sys{options(dir)};
  OIIO::TextureSystem* ref = OIIO::TextureSystem::create(false);
  std::vector<std::vector<float>> levels;
  std::vector<std::array<int, 2>> sizes;
  explicit PatternTexture(int w = 64, int h = 48, const std::string& name = "pattern.tx") : tx(dir / name) {
    write_tx(tx, w, h, 3, pattern(w, h));
    read_levels(tx, levels, sizes);
  }
  ~PatternTexture() { OIIO::TextureSystem::destroy(ref); }
  PatternTexture(const PatternTexture&) = delete;
  PatternTexture& operator=(const PatternTexture&) = delete;
};

TEST(TextureSystem, MagnifiedLookupsEqualOiioCalledDirectly) {
  PatternTexture pt;
  const std::string& tx = pt.tx;
  TextureSystem& sys = pt.sys;
  // The documented fine filter (shading/material/texture.h, docs/scene-format.md): where
  // the footprint is narrower than a quarter texel (64 x 48 here), OIIO's defaults (smart
  // bicubic); elsewhere Dermis's own filter (FineLookups* below).
  const std::vector<TextureContext> contexts = {
      {{0.3f, 0.6f}, {0, 0}, {0, 0}},                         // point lookup
      {{0.71f, 0.2f}, {0.003f, 0.0f}, {0.0f, 0.004f}},        // a fifth of a texel
      {{0.5f, 0.5f}, {0.002f, 0.001f}, {-0.001f, 0.003f}},    // skewed: dt's sign matters
      {{1.37f, -0.4f}, {0.001f, 0}, {0, 0.001f}},             // outside [0, 1]: wrapped
  };
  for (TextureWrap w : {TextureWrap::Periodic, TextureWrap::Clamp, TextureWrap::Black, TextureWrap::Mirror}) {
    auto tex = sys.open(image(tx, "", w));
    for (TextureContext c : contexts) {
      const Rgb want = oiio_lookup(pt.ref, tx, w, c), got = tex->rgb(c);
      for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], want[ch], 1e-6f) << int(w) << " at " << c.uv.x << "," << c.uv.y;
      EXPECT_NEAR(tex->scalar(c), want.r, 1e-6f);
    }
  }
  TextureStats s = sys.stats();
  EXPECT_EQ(s.direct, 1);  // a .tx in the working space is used as it is
  EXPECT_EQ(s.converted, 0);
  EXPECT_EQ(s.oiio_filtered, 0);  // its tiles are read directly
}

/// Bilinear at texel centres of one level's texels (`px`: w x h x 3, row 0 at the top) with
/// OIIO's wrap of integer texel coordinates, written from the definitions.
float bilinear_reference(const std::vector<float>& px, int w, int h, TextureWrap wrap, float s, float t, int ch) {
  auto wrapped = [&](int c, int n, bool& inside) {
    inside = true;
    switch (wrap) {
      case TextureWrap::Black:
        inside = c >= 0 && c < n;
        return c;
      case TextureWrap::Clamp:
        return std::clamp(c, 0, n - 1);
      case TextureWrap::Mirror: {
        int m = ((c % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
      }
      default:
        return ((c % n) + n) % n;
    }
  };
  const float x = s * w - 0.5f, y = t * h - 0.5f;
  const int ix = int(std::floor(x)), iy = int(std::floor(y));
  const float fx = x - float(ix), fy = y - float(iy);
  float v = 0;
  for (int k = 0; k < 4; ++k) {
    bool in_x, in_y;
    const int X = wrapped(ix + (k & 1), w, in_x), Y = wrapped(iy + (k >> 1), h, in_y);
    if (!in_x || !in_y) continue;
    const float weight = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
    v += weight * px[(size_t(Y) * w + X) * 3 + ch];
  }
  return v;
}

TEST(TextureSystem, CoarseLookupsAreOneBilinearProbeOfOneLevel) {
  PatternTexture pt;
  const std::string& tx = pt.tx;
  const auto& levels = pt.levels;
  const auto& sizes = pt.sizes;
  ASSERT_EQ(sizes.size(), 7u);  // 64x48 down to 1x1
  // The documented level: the finest whose texels are at least as wide as the footprint's
  // larger axis (in texels of the finest level).
  auto level_of = [&](const TextureContext& c) {
    const float a = std::hypot(c.duvdx.x * 64, c.duvdx.y * 48), b = std::hypot(c.duvdy.x * 64, c.duvdy.y * 48);
    const float width = std::max(a, b);
    size_t l = 0;
    while (l + 1 < sizes.size() &&
           width * std::max(float(sizes[l][0]) / 64, float(sizes[l][1]) / 48) > 1.0f)
      ++l;
    return l;
  };
  const std::vector<Vec2> points = {{0.3f, 0.6f}, {0.71f, 0.2f}, {0.5f, 0.5f}, {0.02f, 0.97f}, {1.37f, -0.4f}};
  int round = 0, levels_seen = 0;
  std::vector<bool> seen(sizes.size(), false);
  for (TextureWrap w : {TextureWrap::Periodic, TextureWrap::Clamp, TextureWrap::Black, TextureWrap::Mirror}) {
    auto tex = pt.sys.open(image(tx, "", w));
    for (Vec2 uv : points) {
      // Round footprints of 0 to 20 texels (not wider than the whole texture, where OIIO
      // departs from its coarsest level): OIIO's own MipModeOneLevel bilinear picks the
      // same level and the same texels.
      for (float k : {0.0f, 0.5f, 1.3f, 2.5f, 5.0f, 11.0f, 20.0f}) {
        TextureContext c{uv, {k / 64, 0}, {0, k / 48}, TextureFilter::coarse};
        const Rgb want = oiio_lookup(pt.ref, tx, w, c, true), got = tex->rgb(c);
        for (int ch = 0; ch < 3; ++ch)
          EXPECT_NEAR(got[ch], want[ch], 1e-6f) << int(w) << " " << uv.x << "," << uv.y << " k " << k;
        ++round;
      }
      // Any footprint (stretched, skewed): the reference bilinear at the documented level.
      for (auto [dx, dy] : std::vector<std::pair<Vec2, Vec2>>{{{0.02f, 0}, {0, 0.01f}},
                                                               {{0.15f, 0.1f}, {-0.05f, 0.12f}},
                                                               {{0.004f, 0.001f}, {0.001f, -0.06f}},
                                                               {{0.6f, 0}, {0, 0.01f}}}) {
        TextureContext c{uv, dx, dy, TextureFilter::coarse};
        const size_t l = level_of(c);
        seen[l] = true;
        const Rgb got = tex->rgb(c);
        for (int ch = 0; ch < 3; ++ch)
          EXPECT_NEAR(got[ch], bilinear_reference(levels[l], sizes[l][0], sizes[l][1], w, uv.x, 1 - uv.y, ch), 1e-6f)
              << int(w) << " " << uv.x << "," << uv.y << " level " << l << " channel " << ch;
        EXPECT_EQ(tex->scalar(c), got.r);
      }
    }
  }
  for (bool b : seen) levels_seen += b ? 1 : 0;
  EXPECT_GE(levels_seen, 4);
  EXPECT_EQ(round, 4 * 5 * 7);
  EXPECT_EQ(pt.sys.stats().lookup_errors, 0u);
}


/// The documented fine filter of a minified footprint (src/io/texture_tiles.h), written
/// from its definition over the levels' texels: probes a texel apart along the major axis,
/// each a blend of the two levels around the width across it.
float fine_reference(const std::vector<std::vector<float>>& levels, const std::vector<std::array<int, 2>>& sizes,
                     TextureWrap wrap, const TextureContext& c, int ch) {
  const float W = float(sizes[0][0]), H = float(sizes[0][1]);
  const float s = c.uv.x, t = 1 - c.uv.y;
  const Vec2 a{c.duvdx.x * W, -c.duvdx.y * H}, b{c.duvdy.x * W, -c.duvdy.y * H};
  auto len = [](Vec2 x) { return std::sqrt(x.x * x.x + x.y * x.y); };
  const bool a_major = len(a) >= len(b);
  const Vec2 m = a_major ? a : b;
  const Vec2 m_st = a_major ? Vec2{c.duvdx.x, -c.duvdx.y} : Vec2{c.duvdy.x, -c.duvdy.y};
  const float major = len(m);
  const float minor = std::max(major > 0 ? std::abs(a.x * b.y - a.y * b.x) / major : 0.0f, major / 16);
  const int last = int(sizes.size()) - 1;
  const float lod = minor > 1 ? std::log2(minor) : 0.0f;
  const int l0 = std::min(int(std::floor(lod)), last), l1 = std::min(l0 + 1, last);
  const float f1 = l0 < last ? lod - std::floor(lod) : 0.0f;
  const int n = std::clamp(int(std::ceil(major / std::max(minor, 1.0f))), 1, 16);
  float v = 0;
  for (int i = 0; i < n; ++i) {
    const float k = (float(i) + 0.5f) / float(n) - 0.5f;
    const float ps = s + k * m_st.x, pt = t + k * m_st.y;
    v += (1 - f1) * bilinear_reference(levels[size_t(l0)], sizes[size_t(l0)][0], sizes[size_t(l0)][1], wrap, ps, pt, ch);
    if (f1 > 0)
      v += f1 * bilinear_reference(levels[size_t(l1)], sizes[size_t(l1)][0], sizes[size_t(l1)][1], wrap, ps, pt, ch);
  }
  return v / float(n);
}

TEST(TextureSystem, FineLookupsFilterAlongTheFootprintAsDocumented) {
  PatternTexture pt;
  const std::string& tx = pt.tx;
  TextureSystem& sys = pt.sys;
  const auto& levels = pt.levels;
  const auto& sizes = pt.sizes;
  const std::vector<std::pair<Vec2, Vec2>> footprints = {
      {{0.01f, 0}, {0, 0.01f}},              // under a texel both ways: one bilinear probe
      {{0.02f, 0.0f}, {0.0f, 0.01f}},        // about a texel
      {{0.15f, 0.1f}, {-0.05f, 0.12f}},      // wide, anisotropic, skewed: dt's sign matters
      {{0.25f, 0.003f}, {-0.001f, 0.009f}},  // 16 texels long, half a texel wide
      {{0.002f, 0.5f}, {0.3f, 0.001f}},      // two long axes: the longer one leads
      {{0.9f, 0}, {0, 0.001f}},              // beyond 16:1: widened
  };
  const std::vector<Vec2> points = {{0.3f, 0.6f}, {0.71f, 0.2f}, {0.02f, 0.97f}, {1.37f, -0.4f}};
  for (TextureWrap w : {TextureWrap::Periodic, TextureWrap::Clamp, TextureWrap::Black, TextureWrap::Mirror}) {
    auto tex = sys.open(image(tx, "", w));
    for (Vec2 uv : points)
      for (auto [dx, dy] : footprints) {
        TextureContext c{uv, dx, dy};
        const Rgb got = tex->rgb(c);
        for (int ch = 0; ch < 3; ++ch)
          EXPECT_NEAR(got[ch], fine_reference(levels, sizes, w, c, ch), 2e-6f)
              << int(w) << " " << uv.x << "," << uv.y << " footprint " << dx.x << "," << dx.y << " " << dy.x << ","
              << dy.y << " channel " << ch;
      }
  }
  EXPECT_EQ(sys.stats().lookup_errors, 0u);
  // A degenerate footprint reads as a point (one bilinear probe of the finest level, as a
  // footprint under a texel does); a huge one stays finite.
  auto tex = sys.open(image(tx));
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const Rgb point = tex->rgb({{0.3f, 0.6f}, {0.3f / 64, 0}, {0, 0.3f / 48}});
  EXPECT_EQ(tex->rgb({{0.3f, 0.6f}, {nan, 0}, {0, 0.3f / 48}}).g, point.g);  // one bilinear probe
  EXPECT_TRUE(std::isfinite(tex->rgb({{0.3f, 0.6f}, {inf, 1e30f}, {0, 0.01f}}).g));
  EXPECT_TRUE(std::isfinite(tex->rgb({{0.3f, 0.6f}, {1e30f, 0}, {0, 1e30f}}).g));
  EXPECT_TRUE(std::isfinite(point.g));
  // The coarse kernel too: the finest level, as a zero footprint.
  EXPECT_EQ(tex->rgb({{0.3f, 0.6f}, {nan, 0}, {0, nan}, TextureFilter::coarse}).g,
            tex->rgb({{0.3f, 0.6f}, {0, 0}, {0, 0}, TextureFilter::coarse}).g);
}

TEST(TextureSystem, FineLookupsKeepALinearRampAndAverageACheckerboard) {
  TempDir dir;
  // A linear ramp: every centred, normalized filter returns its value at the centre, on
  // every MIP level (a box-filtered ramp is the same ramp); OIIO's own filter too.
  const int n = 64;
  std::vector<float> ramp(size_t(n) * n * 3), checker(size_t(n) * n * 3), stripes(size_t(n) * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) {
        const float s = (float(x) + 0.5f) / n, t = (float(y) + 0.5f) / n;
        ramp[(size_t(y) * n + x) * 3 + c] = 0.25f + 0.5f * s + 0.2f * t;
        checker[(size_t(y) * n + x) * 3 + c] = float((x + y) % 2);
        stripes[(size_t(y) * n + x) * 3 + c] = float(x % 2);  // one-texel stripes along t
      }
  write_tx(dir / "ramp.tx", n, n, 3, ramp);
  write_tx(dir / "checker.tx", n, n, 3, checker);
  write_tx(dir / "stripes.tx", n, n, 3, stripes);
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "ramp.tx", "", TextureWrap::Clamp));
  OIIO::TextureSystem* ref = OIIO::TextureSystem::create(false);
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapClamp;
  int compared = 0;
  for (float u : {0.4f, 0.5f, 0.55f})
    for (float v : {0.45f, 0.5f, 0.6f})
      for (auto [dx, dy] : std::vector<std::pair<Vec2, Vec2>>{{{0.01f, 0}, {0, 0.01f}},
                                                               {{0.05f, 0.01f}, {-0.01f, 0.04f}},
                                                               {{0.2f, 0.0f}, {0.0f, 0.02f}},
                                                               {{0.03f, 0.2f}, {0.01f, -0.003f}}}) {
        TextureContext c{{u, v}, dx, dy};
        const float want = 0.25f + 0.5f * u + 0.2f * (1 - v);
        EXPECT_NEAR(tex->scalar(c), want, 1e-5f) << u << "," << v << " " << dx.x << "," << dy.y;
        float oiio[3];
        ASSERT_TRUE(ref->texture(OIIO::ustring(dir / "ramp.tx"), opt, u, 1 - v, dx.x, -dx.y, dy.x, -dy.y, 3, oiio));
        EXPECT_NEAR(oiio[0], want, 1e-4f);  // OIIO's filter agrees
        ++compared;
      }
  EXPECT_EQ(compared, 36);
  OIIO::TextureSystem::destroy(ref);
  // A one-texel checkerboard: a footprint 8 texels long and half a texel wide averages it
  // to grey along either axis (eight probes a texel apart see alternate texels), where a
  // footprint of a third of a texel at a texel centre is black or white; a round footprint
  // of 4 texels reads a grey MIP level.
  auto chk = sys.open(image(dir / "checker.tx", "", TextureWrap::Periodic));
  for (float u : {0.1f, 0.33f, 0.5f, 0.77f})
    for (float v : {0.2f, 0.5f, 0.81f}) {
      const Vec2 centre{(std::floor(u * n) + 0.5f) / n, (std::floor(v * n) + 0.5f) / n};
      const float point = chk->scalar({centre, {0.3f / n, 0}, {0, 0.3f / n}});
      EXPECT_TRUE(std::abs(point) < 1e-6f || std::abs(point - 1) < 1e-6f) << point;
      EXPECT_NEAR(chk->scalar({{u, v}, {8.0f / n, 0}, {0, 0.5f / n}}), 0.5f, 1e-5f) << u << "," << v;
      EXPECT_NEAR(chk->scalar({{u, v}, {0, 0.5f / n}, {0, 8.0f / n}}), 0.5f, 1e-5f) << u << "," << v;
      EXPECT_NEAR(chk->scalar({{u, v}, {4.0f / n, 0}, {0, 4.0f / n}}), 0.5f, 1e-5f) << u << "," << v;
    }
  // Anisotropic, not blurred across: one-texel stripes seen through a footprint 8 texels
  // long along them and a third of a texel across stay black or white at a stripe's
  // centre (an isotropic filter of the footprint's length would read grey), and average to
  // grey through the same footprint turned across them.
  auto str = sys.open(image(dir / "stripes.tx", "", TextureWrap::Periodic));
  for (int x : {5, 12, 31, 40})
    for (float v : {0.2f, 0.5f, 0.81f}) {
      const float u = (float(x) + 0.5f) / n;
      EXPECT_NEAR(str->scalar({{u, v}, {0.3f / n, 0}, {0, 8.0f / n}}), float(x % 2), 1e-5f) << x << "," << v;
      EXPECT_NEAR(str->scalar({{u, v}, {8.0f / n, 0}, {0, 0.3f / n}}), 0.5f, 1e-5f) << x << "," << v;
    }
}

TEST(TextureSystem, EdgeTilesOfAnImageNotAMultipleOfTheTileSize) {
  // 100 x 70 texels in 64 x 64 tiles: the last column and row of tiles are partly outside
  // the image. Lookups there (read from the tiles directly) equal OIIO's: magnified ones
  // exactly as its smart bicubic, round one-texel footprints as its one-level bilinear.
  PatternTexture pt(100, 70, "edges.tx");
  const std::string& tx = pt.tx;
  for (TextureWrap w : {TextureWrap::Periodic, TextureWrap::Clamp, TextureWrap::Black}) {
    auto tex = pt.sys.open(image(tx, "", w));
    for (Vec2 uv : std::vector<Vec2>{{0.97f, 0.5f}, {0.7f, 0.03f}, {0.99f, 0.02f}, {0.655f, 0.09f}, {0.2f, 0.8f}})
      for (TextureFilter f : {TextureFilter::fine, TextureFilter::coarse}) {
        const float k = f == TextureFilter::fine ? 0.0f : 0.5f;
        TextureContext c{uv, {k / 100, 0}, {0, k / 70}, f};
        const Rgb want = oiio_lookup(pt.ref, tx, w, c, f == TextureFilter::coarse), got = tex->rgb(c);
        for (int ch = 0; ch < 3; ++ch)
          EXPECT_NEAR(got[ch], want[ch], 1e-6f) << int(w) << " " << uv.x << "," << uv.y << " filter " << int(f);
      }
  }
  EXPECT_EQ(pt.sys.stats().oiio_filtered, 0);
}

TEST(TextureSystem, AFileTheTilePathCannotReadIsFilteredByOpenImageIO) {
  TempDir dir;
  // Tiles of 48 x 48 texels (not a power of two): used directly (tiled, MIP-mapped, in the
  // working space), but filtered by TextureSystem::texture with the documented options.
  const std::string tx = dir / "odd_tiles.tx";
  {
    const std::vector<float> px = pattern(64, 48);
    OIIO::ImageSpec spec(64, 48, 3, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf buf(spec, const_cast<float*>(px.data()));
    OIIO::ImageSpec config;
    config.format = OIIO::TypeDesc::FLOAT;
    config.tile_width = config.tile_height = 48;
    config.attribute("maketx:fileformatname", "tiff");
    ASSERT_TRUE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, tx, config));
    auto in = OIIO::ImageInput::open(tx);
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().tile_width, 48);
  }
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(tx, "", TextureWrap::Clamp));
  OIIO::TextureSystem* ref = OIIO::TextureSystem::create(false);
  for (TextureFilter f : {TextureFilter::fine, TextureFilter::coarse})
    for (auto [dx, dy] : std::vector<std::pair<Vec2, Vec2>>{
             {{0, 0}, {0, 0}}, {{0.02f, 0.0f}, {0.0f, 0.01f}}, {{0.15f, 0.1f}, {-0.05f, 0.12f}}}) {
      TextureContext c{{0.61f, 0.33f}, dx, dy, f};
      OIIO::TextureOpt opt;
      opt.swrap = opt.twrap = OIIO::TextureOpt::WrapClamp;
      const bool point = dx.x == 0 && dy.y == 0;
      if (f == TextureFilter::coarse || !point) opt.interpmode = OIIO::TextureOpt::InterpBilinear;
      if (f == TextureFilter::coarse) opt.mipmode = OIIO::TextureOpt::MipModeOneLevel;
      float want[3];
      ASSERT_TRUE(ref->texture(OIIO::ustring(tx), opt, c.uv.x, 1 - c.uv.y, dx.x, -dx.y, dy.x, -dy.y, 3, want));
      const Rgb got = tex->rgb(c);
      EXPECT_EQ(got.r, want[0]) << int(f) << " " << dx.x;
      EXPECT_EQ(got.g, want[1]);
      EXPECT_EQ(got.b, want[2]);
    }
  OIIO::TextureSystem::destroy(ref);
  const TextureStats st = sys.stats();
  EXPECT_EQ(st.direct, 1);
  EXPECT_EQ(st.lookup_errors, 0u);
  // Reported, with the reason, for the render's log.
  EXPECT_EQ(st.oiio_filtered, 1);
  ASSERT_EQ(st.oiio_filtered_notes.size(), 1u);
  EXPECT_NE(st.oiio_filtered_notes[0].find("odd_tiles.tx: tiles of 48x48 texels"), std::string::npos)
      << st.oiio_filtered_notes[0];
}

TEST(TextureSystem, VRunsUpTheImage) {
  TempDir dir;
  // Top half red, bottom half blue (row 0 is the top of the file).
  std::vector<float> px(16 * 16 * 3, 0.0f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) px[(y * 16 + x) * 3 + (y < 8 ? 0 : 2)] = 1.0f;
  write_image(dir / "updown.png", 16, 16, 3, px);
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "updown.png", "Raw"));
  Rgb top = tex->rgb({{0.5f, 0.9f}, {}, {}}), bottom = tex->rgb({{0.5f, 0.1f}, {}, {}});
  EXPECT_NEAR(top.r, 1.0f, 1e-3f);
  EXPECT_NEAR(top.b, 0.0f, 1e-3f);
  EXPECT_NEAR(bottom.b, 1.0f, 1e-3f);
  EXPECT_NEAR(bottom.r, 0.0f, 1e-3f);
}

TEST(TextureSystem, BumpGradientComesFromOneFilteredLookup) {
  TempDir dir;
  // h(u, v) = 0.5 u + 0.25 v^2 (v up: row 0 is v = 1), raw float texels.
  const int n = 128;
  std::vector<float> px(size_t(n) * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float u = (float(x) + 0.5f) / float(n), v = 1.0f - (float(y) + 0.5f) / float(n);
      for (int c = 0; c < 3; ++c) px[(size_t(y) * n + x) * 3 + c] = 0.5f * u + 0.25f * v * v;
    }
  write_image(dir / "ramp.exr", n, n, 3, px, OIIO::TypeDesc::FLOAT);
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "ramp.exr", "Raw", TextureWrap::Clamp));
  const uint64_t before = sys.lookups();
  int points = 0;
  // Both filters: OIIO's fine one, and the coarse probe read from the tiles directly.
  for (TextureFilter f : {TextureFilter::fine, TextureFilter::coarse})
  for (float u : {0.2f, 0.45f, 0.7f})
    for (float v : {0.25f, 0.5f, 0.8f}) {
      TextureContext c{{u, v}, {1.0f / n, 0}, {0, 1.0f / n}, f};
      Vec2 g, fd;
      const float h = tex->scalar_gradient(c, {1.0f / n, 1.0f / n}, g);
      EXPECT_NEAR(h, 0.5f * u + 0.25f * v * v, 2e-3f) << u << " " << v;
      // The closed form (v increases upwards: the sign of OIIO's t is undone).
      EXPECT_NEAR(g.x, 0.5f, 0.02f) << u << " " << v;
      EXPECT_NEAR(g.y, 0.5f * v, 0.02f) << u << " " << v;
      // The same as the generic forward differences over a texel.
      tex->Texture::scalar_gradient(c, {1.0f / n, 1.0f / n}, fd);
      EXPECT_NEAR(g.x, fd.x, 0.02f);
      EXPECT_NEAR(g.y, fd.y, 0.02f);
      ++points;
    }
  // One lookup per gradient, three per forward difference.
  EXPECT_EQ(sys.lookups() - before, uint64_t(points * (1 + 3)));
}

/// UDIM tile `tile` of a constant colour, optionally white in its top half.
void write_tile(const TempDir& dir, const std::string& stem, int tile, Rgb c, bool white_top = false) {
  std::vector<float> px(32 * 32 * 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      float* p = &px[(y * 32 + x) * 3];
      const bool w = white_top && y < 16;
      p[0] = w ? 1 : c.r, p[1] = w ? 1 : c.g, p[2] = w ? 1 : c.b;
    }
  write_image(dir / (stem + "." + std::to_string(tile) + ".png"), 32, 32, 3, px);
}

TEST(TextureSystem, UdimPicksTheTileOfTheUv) {
  TempDir dir;
  write_tile(dir, "paint", 1001, Rgb(1, 0, 0));
  write_tile(dir, "paint", 1002, Rgb(0, 1, 0));
  write_tile(dir, "paint", 1011, Rgb(0, 0, 1), /*white_top=*/true);
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "paint.<UDIM>.png", "Raw"));
  auto at = [&](float u, float v) { return tex->rgb({{u, v}, {0.001f, 0}, {0, 0.001f}}); };
  EXPECT_NEAR(at(0.5f, 0.5f).r, 1, 1e-3);  // 1001
  EXPECT_NEAR(at(0.5f, 0.5f).g, 0, 1e-3);
  EXPECT_NEAR(at(1.5f, 0.5f).g, 1, 1e-3);  // 1002
  EXPECT_NEAR(at(1.5f, 0.5f).r, 0, 1e-3);
  EXPECT_NEAR(at(0.5f, 1.2f).b, 1, 1e-3);  // 1011, lower half: blue
  EXPECT_NEAR(at(0.5f, 1.2f).r, 0, 1e-3);
  EXPECT_NEAR(at(0.5f, 1.8f).r, 1, 1e-3);  // 1011, upper half: white (v runs up in the tile)
  Rgb missing = at(1.5f, 1.5f);            // 1012 does not exist: black
  EXPECT_EQ(missing.r + missing.g + missing.b, 0.0f);
  Rgb outside = at(-0.5f, 0.5f);
  EXPECT_EQ(outside.r + outside.g + outside.b, 0.0f);
  // Each tile filters within itself: at the shared edge of 1001 and 1002 the left side
  // stays red, the right side green.
  EXPECT_GT(at(0.999f, 0.5f).r, 0.99f);
  EXPECT_GT(at(1.001f, 0.5f).g, 0.99f);
  TextureStats s = sys.stats();
  EXPECT_EQ(s.files, 3);
  EXPECT_EQ(s.converted, 3);
  // A bare file name is in the working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  auto bare = sys.open(image("paint.<UDIM>.png", "Raw"));
  fs::current_path(cwd);
  EXPECT_NEAR(bare->rgb({{1.5f, 0.5f}, {}, {}}).g, 1, 1e-3);
}

TEST(TextureSystem, AUdimSetChecksTheCachesLayoutOncePerLayout) {
  // Opening a texture reads one tile to check that the cache holds it as the file lays it
  // out; that answer depends on the layout, not on the file, so a UDIM set of tiles of one
  // layout reads one tile at open, not one per tile. Another layout (a grey set) is
  // checked once more; every tile is still read through the tile path.
  TempDir dir;
  for (int tile : {1001, 1002, 1003, 1011, 1012, 1013}) write_tile(dir, "paint", tile, Rgb(float(tile - 1000) / 17.0f, 0.5f, 0.2f));
  for (int tile : {1001, 1002}) {
    std::vector<float> px(32 * 32, 0.25f * float(tile - 1000));
    write_image(dir / ("grey." + std::to_string(tile) + ".png"), 32, 32, 1, px);
  }
  TextureSystem sys(options(dir));
  auto paint = sys.open(image(dir / "paint.<UDIM>.png", "Raw"));
  EXPECT_EQ(sys.stats().files, 6);
  EXPECT_EQ(sys.stats().layout_checks, 1);
  auto grey = sys.open(image(dir / "grey.<UDIM>.png", "Raw"));
  EXPECT_EQ(sys.stats().layout_checks, 2);
  EXPECT_EQ(sys.stats().oiio_filtered, 0);
  EXPECT_NEAR(paint->rgb({{2.5f, 1.5f}, {}, {}}).r, 13.0f / 17.0f, 3e-3);  // 1013 (8-bit)
  EXPECT_NEAR(grey->scalar({{1.5f, 0.5f}, {}, {}}), 0.5f, 3e-3);   // 1002 (8-bit)
}

/// A UDIM tile of `w` x `h` texels and `nch` channels with a pattern of its own (`seed`).
void write_pattern_tile(const TempDir& dir, const std::string& stem, int tile, int w, int h, int nch, int seed,
                        OIIO::TypeDesc type = OIIO::TypeDesc::UINT8) {
  std::vector<float> px(size_t(w) * size_t(h) * size_t(nch));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nch; ++c)
        px[(size_t(y) * size_t(w) + size_t(x)) * size_t(nch) + size_t(c)] =
            0.5f + 0.5f * std::sin(0.23f * float(x * (c + 1) + seed) + 0.17f * float(y * (seed + 2)) + float(tile));
  write_image(dir / (stem + "." + std::to_string(tile) + ".png"), w, h, nch, px, type);
}

TEST(TextureSystem, JointLookupsEqualTheLookupsOneByOneBitForBit) {
  // A point's albedo, bump and coat roughness are looked up together when their files are
  // laid out alike (Texture::joins): one UDIM tile, kernel, MIP level and set of weights for
  // all. Each result must be exactly the one the texture gives alone, with every kernel
  // (coarse, magnified bicubic, fine within a texel, anisotropic across levels), across
  // tile edges and wraps, and each counts as one lookup.
  TempDir dir;
  for (int tile : {1001, 1002, 1011}) {
    write_pattern_tile(dir, "albedo", tile, 96, 80, 3, 1);
    write_pattern_tile(dir, "bump", tile, 96, 80, 1, 2, OIIO::TypeDesc::UINT16);
    write_pattern_tile(dir, "rough", tile, 96, 80, 1, 3);
    write_pattern_tile(dir, "small", tile, 48, 80, 1, 4);  // other levels: never joined
  }
  write_pattern_tile(dir, "gap", 1001, 96, 80, 1, 5);  // other tiles present: never joined
  write_pattern_tile(dir, "gap", 1002, 96, 80, 1, 5);
  write_pattern_tile(dir, "gap", 1012, 96, 80, 1, 5);
  TextureSystem sys(options(dir));
  auto albedo = sys.open(image(dir / "albedo.<UDIM>.png", "Raw"));
  auto bump = sys.open(image(dir / "bump.<UDIM>.png", "Raw"));
  auto rough = sys.open(image(dir / "rough.<UDIM>.png", "Raw"));
  auto small = sys.open(image(dir / "small.<UDIM>.png", "Raw"));
  auto gap = sys.open(image(dir / "gap.<UDIM>.png", "Raw"));
  // One file each, mirrored (UDIM tiles are filtered within themselves, whatever the wrap).
  auto m_albedo = sys.open(image(dir / "albedo.1002.png", "Raw", TextureWrap::Mirror));
  auto m_bump = sys.open(image(dir / "bump.1002.png", "Raw", TextureWrap::Mirror));
  auto m_rough = sys.open(image(dir / "rough.1002.png", "Raw", TextureWrap::Mirror));
  auto clamped = sys.open(image(dir / "rough.1002.png", "Raw", TextureWrap::Clamp));
  EXPECT_TRUE(albedo->joins(*bump));
  EXPECT_TRUE(bump->joins(*rough));
  EXPECT_TRUE(m_albedo->joins(*m_rough));
  EXPECT_FALSE(albedo->joins(*small));
  EXPECT_FALSE(albedo->joins(*gap));
  EXPECT_FALSE(albedo->joins(*m_albedo));  // a UDIM set and one file
  EXPECT_FALSE(m_albedo->joins(*clamped));  // another wrap
  TextureSystem other(options(dir));
  EXPECT_FALSE(albedo->joins(*other.open(image(dir / "bump.<UDIM>.png", "Raw"))));  // another system

  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uu(-0.05f, 2.0f), vv(-0.05f, 1.999f), e(-1, 1);
  int points = 0;
  const uint64_t before = sys.lookups();
  for (int i = 0; i < 8000; ++i) {
    const bool udim = i % 2 == 0;
    const Texture *ta = udim ? albedo.get() : m_albedo.get(), *tb = udim ? bump.get() : m_bump.get(),
                  *tr = udim ? rough.get() : m_rough.get();
    // Footprints from a hundredth of a texel (magnified) to tens of texels, stretched.
    const float scale = std::pow(10.0f, -4 + 3.5f * float(i % 100) / 100.0f);
    TextureContext c{{uu(rng), vv(rng)},
                     {scale * e(rng), scale * e(rng)},
                     {scale * 0.2f * e(rng), scale * e(rng)},
                     i % 3 == 0 ? TextureFilter::coarse : TextureFilter::fine};
    if (i % 7 == 0) c.uv = {std::round(c.uv.x * 4) / 4, std::round(c.uv.y * 4) / 4};  // tile and texel edges
    float a[3], h, r;
    Vec2 g;
    const TextureRequest req[3] = {{ta, 3, a, nullptr, {}}, {tb, 1, &h, &g, {}}, {tr, 1, &r, nullptr, {}}};
    ta->lookup_joint(c, req, 3);
    const Rgb a1 = ta->rgb(c);
    Vec2 g1;
    const float h1 = tb->scalar_gradient(c, {}, g1), r1 = tr->scalar(c);
    ASSERT_EQ(std::memcmp(a, &a1, sizeof a), 0) << i;
    ASSERT_EQ(std::memcmp(&h, &h1, sizeof h), 0) << i;
    ASSERT_EQ(std::memcmp(&g, &g1, sizeof g), 0) << i;
    ASSERT_EQ(std::memcmp(&r, &r1, sizeof r), 0) << i;
    ++points;
  }
  EXPECT_EQ(sys.lookups() - before, uint64_t(points) * 6);
  EXPECT_EQ(sys.first_lookup_error(), "");
}

TEST(TextureSystem, ConvertsOncePerContent) {
  TempDir dir;
  write_image(dir / "a.png", 40, 30, 3, pattern(40, 30));
  {
    TextureSystem sys(options(dir));
    sys.open(image(dir / "a.png"));
    sys.open(image(dir / "a.png"));  // the same texture again: nothing new
    TextureStats s = sys.stats();
    EXPECT_EQ(s.converted, 1);
    EXPECT_EQ(s.cache_hits, 0);
    EXPECT_GT(s.convert_seconds, 0.0);
  }
  int tx_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "cache")) {
    EXPECT_EQ(e.path().extension(), ".tx") << e.path();  // no temporary left behind
    ++tx_files;
    auto in = OIIO::ImageInput::open(e.path().string());
    ASSERT_TRUE(in);
    EXPECT_GT(in->spec().tile_width, 0);                     // tiled
    EXPECT_TRUE(in->seek_subimage(0, 1));                    // MIP-mapped
    EXPECT_EQ(in->spec(0, 0).format, OIIO::TypeDesc::HALF);  // linear texels of 8-bit paint
  }
  EXPECT_EQ(tx_files, 1);
  // A second process (here a second system) finds it, as does a copy under another name.
  std::filesystem::copy_file(dir / "a.png", dir / "copy_of_a.png");
  {
    TextureSystem sys(options(dir));
    sys.open(image(dir / "a.png"));
    sys.open(image(dir / "copy_of_a.png"));
    TextureStats s = sys.stats();
    EXPECT_EQ(s.converted, 0);
    EXPECT_EQ(s.cache_hits, 1);  // one content, found once; the copy resolves to it too
  }
  // Changed content, or another colour space: converted again.
  std::vector<float> px = pattern(40, 30);
  px[5] = 1.0f - px[5];
  write_image(dir / "a.png", 40, 30, 3, px);
  {
    TextureSystem sys(options(dir));
    sys.open(image(dir / "a.png"));
    sys.open(image(dir / "copy_of_a.png", "Gamma 2.2 Rec.709 - Texture"));
    EXPECT_EQ(sys.stats().converted, 2);
  }
}

/// The OCIO conversion of `c` from `space` to lin_rec709 in the bundled config.
Rgb ocio_convert(const std::string& space, Rgb c) {
  OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(bundled_ocio_config().c_str());
  float px[3] = {c.r, c.g, c.b};
  config->getProcessor(space.c_str(), "lin_rec709")->getDefaultCPUProcessor()->applyRGB(px);
  return {px[0], px[1], px[2]};
}

float to_half(float x) { return float(half(x)); }

TEST(TextureSystem, ColourSpacesConvertTexelsExactlyAsOcioSays) {
  TempDir dir;
  // 8 x 8 blocks of constant codes, so that every filter returns the block's texel.
  const std::vector<Rgb> codes = {{0.2f, 0.5f, 0.8f}, {1.0f, 0.0f, 0.25f}, {0.05f, 0.9f, 0.6f}, {0.5f, 0.5f, 0.5f}};
  std::vector<float> px(32 * 8 * 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 32; ++x) {
      Rgb c = codes[size_t(x / 8)];
      float* p = &px[(y * 32 + x) * 3];
      // why: the file stores bytes; the test expects the byte's value, not the float's.
      p[0] = std::round(c.r * 255) / 255, p[1] = std::round(c.g * 255) / 255, p[2] = std::round(c.b * 255) / 255;
    }
  write_image(dir / "blocks.png", 32, 8, 3, px);
  TextureSystem sys(options(dir));
  for (const std::string& space :
       {std::string(""), std::string("sRGB - Texture"), std::string("Gamma 2.2 Rec.709 - Texture"),
        std::string("ACEScg"), std::string("Linear Rec.2020"), std::string("Raw")}) {
    auto tex = sys.open(image(dir / "blocks.png", space));
    for (size_t i = 0; i < codes.size(); ++i) {
      const float* p = &px[(4 * 32 + i * 8 + 4) * 3];
      Rgb stored(p[0], p[1], p[2]);
      // The default of an 8-bit file is sRGB - Texture; Raw is never converted.
      Rgb want = space == "Raw" ? stored : ocio_convert(space.empty() ? "sRGB - Texture" : space, stored);
      if (space != "Raw") want = Rgb(to_half(want.r), to_half(want.g), to_half(want.b));  // stored as half
      Rgb got = tex->rgb({{(float(i) * 8 + 4) / 32.0f, 0.5f}, {}, {}});
      // why: the filter's weights sum to one only to float rounding.
      const float tol = 4e-7f;
      EXPECT_NEAR(got.r, want.r, tol * std::max(1.0f, want.r)) << space << " block " << i;
      EXPECT_NEAR(got.g, want.g, tol * std::max(1.0f, want.g)) << space << " block " << i;
      EXPECT_NEAR(got.b, want.b, tol * std::max(1.0f, want.b)) << space << " block " << i;
    }
  }
  // The conversion really happened: the sRGB curve decodes code 128/255 to about 0.2159.
  const double srgb = std::pow((128.0 / 255 + 0.055) / 1.055, 2.4);
  EXPECT_NEAR(sys.open(image(dir / "blocks.png"))->rgb({{28 / 32.0f, 0.5f}, {}, {}}).g, srgb, 2e-4);
}

TEST(TextureSystem, DefaultColourSpacesByFileTypeAndUse) {
  TempDir dir;
  std::vector<float> grey(8 * 8 * 3, 0.5f);
  write_image(dir / "grey8.png", 8, 8, 3, grey);
  write_image(dir / "grey.exr", 8, 8, 3, grey, OIIO::TypeDesc::HALF);
  TextureSystem sys(options(dir));
  const TextureContext c{{0.5f, 0.5f}, {}, {}};
  const float code = std::round(0.5f * 255) / 255;
  EXPECT_NEAR(sys.open(image(dir / "grey8.png"))->rgb(c).g, ocio_convert("sRGB - Texture", Rgb(code)).g, 1e-3f);
  EXPECT_NEAR(sys.open(image(dir / "grey.exr"))->rgb(c).g, 0.5f, 1e-6f);  // float: lin_rec709
  TextureDesc bump = image(dir / "grey8.png");
  bump.data = true;  // a scalar input: raw numbers
  EXPECT_NEAR(sys.open(bump)->scalar(c), code, 1e-6f);
}

TEST(TextureSystem, ErrorsNameTheTexturesKey) {
  TempDir dir;
  {
    std::ofstream f(dir / "garbage.png");
    f << "this is not a PNG file at all";
  }
  write_image(dir / "ok.png", 4, 4, 3, std::vector<float>(48, 0.5f));
  TextureSystem sys(options(dir));
  std::string e = error_of(sys, image(dir / "garbage.png"));
  EXPECT_TRUE(has(e, "shot.json: /materials/skin/albedo/texture: cannot read texture")) << e;
  EXPECT_TRUE(has(e, "garbage.png")) << e;
  e = error_of(sys, image(dir / "missing.png"));
  EXPECT_TRUE(has(e, "/materials/skin/albedo/texture: cannot read texture")) << e;
  e = error_of(sys, image(dir / "ok.png", "sRGB-Textur"));
  EXPECT_TRUE(has(e, "shot.json: /materials/skin/albedo/colorspace: unknown colour space \"sRGB-Textur\"")) << e;
  EXPECT_TRUE(has(e, "srgb_texture")) << e;  // lists what the config has
  e = error_of(sys, image(dir / "none.<UDIM>.png"));
  EXPECT_TRUE(has(e, "/materials/skin/albedo/texture: no tile")) << e;
  // open_all reports every problem of the shot at once.
  std::vector<MaterialDesc> materials(2);
  materials[0].albedo.texture = image(dir / "garbage.png");
  materials[1].bump = image(dir / "ok.png", "nope");
  materials[1].bump->location = "/materials/wax/bump";
  try {
    sys.open_all(materials);
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    ASSERT_EQ(err.entries().size(), 2u);
    EXPECT_EQ(err.entries()[0].location, "/materials/skin/albedo/texture");
    EXPECT_EQ(err.entries()[1].location, "/materials/wax/bump/colorspace");
  }
}

TEST(TextureSystem, CountsLookupsFromEveryThread) {
  TempDir dir;
  write_tx(dir / "p.tx", 16, 16, 3, pattern(16, 16));
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "p.tx"));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 1000; ++i) tex->rgb({{float(i) / 1000, float(t) / 4}, {}, {}});
    });
  for (auto& t : threads) t.join();
  tex->scalar({{0.5f, 0.5f}, {}, {}});
  EXPECT_EQ(sys.lookups(), 4001u);
  TextureStats s = sys.stats();
  EXPECT_EQ(s.lookups, 4001u);
  EXPECT_EQ(s.lookup_errors, 0u);
  EXPECT_EQ(s.cache_mb, 64);
  EXPECT_GT(s.bytes_read, 0);
}

TEST(TextureSystem, ThreadsThatComeAndGoReadTheSameTexels) {
  // Short-lived threads one after another (whose ids the system recycles) each read the
  // texture through their own tiles; every value equals the main thread's, and the cache
  // is left consistent (a thread's memo outlives the thread, its OpenImageIO per-thread
  // record does not).
  TempDir dir;
  write_tx(dir / "p.tx", 200, 130, 3, pattern(200, 130));
  TextureSystem sys(options(dir));
  auto tex = sys.open(image(dir / "p.tx"));
  std::vector<TextureContext> contexts;
  for (int i = 0; i < 64; ++i)
    contexts.push_back({{float(i % 8) / 8 + 0.03f, float(i / 8) / 8 + 0.05f},
                        {0.002f * float(i % 5), 0},
                        {0, 0.003f * float(i % 3)},
                        i % 2 ? TextureFilter::coarse : TextureFilter::fine});
  std::vector<Rgb> want;
  for (const TextureContext& c : contexts) want.push_back(tex->rgb(c));
  int mismatches = 0;
  for (int round = 0; round < 24; ++round)
    std::thread([&] {
      for (size_t k = 0; k < contexts.size(); ++k) {
        const Rgb got = tex->rgb(contexts[k]);
        mismatches += got.r != want[k].r || got.g != want[k].g || got.b != want[k].b ? 1 : 0;
      }
    }).join();
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(sys.stats().lookup_errors, 0u);
}

TEST(TextureSystem, TilesPinnedByAThreadStayWithinTheirBudget) {
  // A thread's memo pins the tiles it reads (texture_tiles::Memo); pinned tiles cannot be
  // evicted, so their bytes must stay within the memo's budget however many tiles it
  // touches, and every texel must still be the file's after the memo empties itself.
  TempDir dir;
  const int w = 512, h = 512;  // 64 tiles of 64 x 64 at the finest level
  write_tx(dir / "big.tx", w, h, 3, pattern(w, h));
  std::vector<std::vector<float>> levels;
  std::vector<std::array<int, 2>> sizes;
  read_levels(dir / "big.tx", levels, sizes);
  OIIO::ImageCache* ic = OIIO::ImageCache::create(false);
  {
    texture_tiles::File f;
    std::string why;
    texture_tiles::LayoutChecks checks;
    ASSERT_TRUE(texture_tiles::describe(*ic, dir / "big.tx", 0, checks, f, why)) << why;
    ASSERT_EQ(f.levels[0].tile_width, 64);
    const size_t tile_bytes = 64 * 64 * 3 * 4;  // float texels
    for (size_t budget_tiles : {size_t(1), size_t(5), size_t(1000)}) {
      texture_tiles::Memo memo(ic, budget_tiles * tile_bytes);
      size_t most = 0;
      uint32_t state = 12345;
      int wrong = 0;
      for (int k = 0; k < 4000; ++k) {
        state = state * 1664525u + 1013904223u;
        const int level = int(state >> 30) % 2;
        const int lw = sizes[size_t(level)][0], lh = sizes[size_t(level)][1];
        const int x = int((state >> 8) % uint32_t(lw)), y = int((state >> 19) % uint32_t(lh));
        int x0 = 0, y0 = 0;
        std::string error;
        memo.begin();  // each read its own set, as one probe's texels are
        const void* texels = memo.tile(f, level, x, y, x0, y0, error);
        ASSERT_TRUE(texels) << error;
        most = std::max(most, memo.pinned_bytes());
        // The budget, and beyond it the current set's one tile.
        ASSERT_LE(memo.pinned_bytes(), budget_tiles * tile_bytes + tile_bytes);
        const float* t = static_cast<const float*>(texels) + (size_t(y - y0) * 64 + size_t(x - x0)) * 3;
        const float* want = &levels[size_t(level)][(size_t(y) * size_t(lw) + size_t(x)) * 3];
        wrong += t[0] != want[0] || t[1] != want[1] || t[2] != want[2] ? 1 : 0;
      }
      EXPECT_EQ(wrong, 0) << budget_tiles;
      // The budget binds where it is small, and a large one lets the memo keep many tiles.
      if (budget_tiles == 5) {
        EXPECT_GE(most, 4 * tile_bytes);
      }
      if (budget_tiles == 1000) {
        EXPECT_GE(most, 40 * tile_bytes);
      }
    }
  }
  OIIO::ImageCache::destroy(ic);
}

TEST(TextureSystem, TexelsAcrossTilesStayValidWhileTheMemoLetsTilesGo) {
  // A probe at a tile corner reads texels of four tiles, found one after the other. The
  // memo may have to let a tile go while it finds the next (its slot taken, or its budget
  // passed: here a budget of one tile); the tiles of one probe must stay pinned until its
  // texels are read, or a small cache evicts them under it. Bilinear probes at tile corners
  // and bicubic ones across them, against the texels read by ImageInput.
  TempDir dir;
  const int w = 256, h = 256;  // 4 x 4 tiles of 64 x 64
  write_tx(dir / "big.tx", w, h, 3, pattern(w, h));
  std::vector<std::vector<float>> levels;
  std::vector<std::array<int, 2>> sizes;
  read_levels(dir / "big.tx", levels, sizes);
  OIIO::ImageCache* ic = OIIO::ImageCache::create(false);
  ic->attribute("max_memory_MB", 0.05f);  // about one float RGB tile: released tiles go
  {
    texture_tiles::File f;
    std::string why;
    texture_tiles::LayoutChecks checks;
    ASSERT_TRUE(texture_tiles::describe(*ic, dir / "big.tx", 0, checks, f, why)) << why;
    texture_tiles::Memo memo(ic, 64 * 64 * 3 * 4);
    int wrong = 0, lookups = 0;
    for (int ty = 1; ty < 4; ++ty)
      for (int tx = 1; tx < 4; ++tx)
        for (float dx : {-0.3f, 0.2f})
          for (float dy : {-0.4f, 0.1f}) {
            // Between texels 63 and 64 (a tile edge) on both axes: four tiles.
            const float s = (float(tx * 64) + dx) / float(w), t = (float(ty * 64) + dy) / float(h);
            float out[3], dds = 0, ddt = 0;
            std::string error;
            ASSERT_TRUE(texture_tiles::bilinear(f, memo, texture_tiles::Wrap::periodic, texture_tiles::Wrap::periodic, s,
                                                t, 0, 0, 0, 0, 3, out, &dds, &ddt, error))
                << error;
            for (int c = 0; c < 3; ++c)
              wrong += std::abs(out[c] - bilinear_reference(levels[0], w, h, TextureWrap::Periodic, s, t, c)) > 1e-5f;
            ++lookups;
            float cubic[3];
            ASSERT_TRUE(texture_tiles::bicubic(f, memo, texture_tiles::Wrap::periodic, texture_tiles::Wrap::periodic, s, t,
                                               3, cubic, nullptr, nullptr, error))
                << error;
            // The B-spline of 4 x 4 texels lies within their range.
            wrong += !(cubic[0] >= -1e-5f && cubic[0] <= 1 + 1e-5f);
          }
    EXPECT_EQ(wrong, 0) << lookups << " lookups";
    // The budget and the last lookup's four tiles at most.
    const size_t tile_bytes = 64 * 64 * 3 * 4;
    EXPECT_LE(memo.pinned_bytes(), 5 * tile_bytes);
    // The protocol itself: every tile returned since begin() is still pinned, whatever
    // the budget says, and the next begin() lets them go.
    memo.begin();
    std::string error;
    for (int k = 0; k < 4; ++k) {
      int x0 = 0, y0 = 0;
      ASSERT_TRUE(memo.tile(f, 0, 63 + k % 2, 63 + k / 2, x0, y0, error)) << error;
    }
    EXPECT_GE(memo.pinned_bytes(), 4 * tile_bytes);
    memo.begin();
    int x0 = 0, y0 = 0;
    ASSERT_TRUE(memo.tile(f, 0, 200, 200, x0, y0, error)) << error;  // a fifth tile
    EXPECT_LE(memo.pinned_bytes(), 2 * tile_bytes);
  }
  OIIO::ImageCache::destroy(ic);
}

TEST(TextureSystem, DefaultCacheFolder) {
  {
    test::EnvGuard a("DERMIS_TEXTURE_CACHE", std::string("/some/where"));
    EXPECT_EQ(default_texture_cache_dir(), "/some/where");
  }
  test::EnvGuard a("DERMIS_TEXTURE_CACHE", std::nullopt);
  test::EnvGuard x("XDG_CACHE_HOME", std::string("/xdg"));
  EXPECT_EQ(default_texture_cache_dir(), "/xdg/dermis/textures");
  test::EnvGuard y("XDG_CACHE_HOME", std::nullopt);
  test::EnvGuard h("HOME", std::string("/home/u"));
  EXPECT_EQ(default_texture_cache_dir(), "/home/u/.cache/dermis/textures");
}

}  // namespace
}  // namespace dermis
