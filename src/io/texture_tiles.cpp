#include "src/io/texture_tiles.h"

#include <OpenImageIO/half.h>
#include <OpenImageIO/ustring.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace dermis::texture_tiles {

namespace {

bool format_of(OIIO::TypeDesc t, Format& f) {
  if (t == OIIO::TypeDesc::UINT8) f = Format::u8;
  else if (t == OIIO::TypeDesc::UINT16) f = Format::u16;
  else if (t == OIIO::TypeDesc::HALF) f = Format::f16;
  else if (t == OIIO::TypeDesc::FLOAT) f = Format::f32;
  else return false;
  return true;
}

inline float texel(const void* p, Format f, size_t i) {
  switch (f) {
    case Format::u8:
      return float(static_cast<const uint8_t*>(p)[i]) * (1.0f / 255.0f);
    case Format::u16:
      return float(static_cast<const uint16_t*>(p)[i]) * (1.0f / 65535.0f);
    case Format::f16:
      return float(static_cast<const half*>(p)[i]);
    case Format::f32:
      return static_cast<const float*>(p)[i];
  }
  return 0;
}

/// Texel coordinate `c` of a row `w` texels wide, wrapped; false where the wrap is black.
inline bool wrap(Wrap m, int& c, int w) {
  switch (m) {
    case Wrap::black:
      return c >= 0 && c < w;
    case Wrap::clamp:
      c = std::clamp(c, 0, w - 1);
      return true;
    case Wrap::periodic:
      c %= w;
      if (c < 0) c += w;
      return true;
    case Wrap::mirror: {
      const int period = 2 * w;
      c %= period;
      if (c < 0) c += period;
      if (c >= w) c = period - 1 - c;
      return true;
    }
  }
  return false;
}

/// True when the k x k texels from (ix, iy) lie inside the level and in one of its tiles.
inline bool in_one_tile(const Level& L, int ix, int iy, int k) {
  return ix >= 0 && iy >= 0 && ix + k - 1 < L.width && iy + k - 1 < L.height &&
         (ix & (L.tile_width - 1)) + k - 1 < L.tile_width && (iy & (L.tile_height - 1)) + k - 1 < L.tile_height;
}

/// Where texel (x, y) of a level starts in the texels of its tile (origin x0, y0).
inline size_t texel_index(const Level& L, size_t channels, int x, int y, int x0, int y0) {
  return (size_t(y - y0) * size_t(L.tile_width) + size_t(x - x0)) * channels;
}

}  // namespace

int LayoutChecks::find(uint64_t key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [k, same] : known_)
    if (k == key) return same ? 1 : 0;
  return -1;
}

void LayoutChecks::remember(uint64_t key, bool same) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++reads_;
  for (const auto& kv : known_)
    if (kv.first == key) return;
  known_.emplace_back(key, same);
}

int LayoutChecks::tiles_read() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reads_;
}

bool describe(OIIO::ImageCache& ic, const std::string& path, uint32_t id, LayoutChecks& checks, File& out,
              std::string& why) {
  auto no = [&why](std::string reason) {
    why = std::move(reason);
    return false;
  };
  OIIO::ImageCache::ImageHandle* h = ic.get_image_handle(OIIO::ustring(path));
  if (!h || !ic.good(h)) return no("OpenImageIO cannot open it from its cache");
  File f;
  f.handle = h;
  f.id = id;
  bool per_channel_formats = false;  // of the finest level: part of the layout checked below
  for (int l = 0;; ++l) {
    const OIIO::ImageSpec* sp = ic.imagespec(h, nullptr, 0, l);
    if (!sp) break;
    if (l == 0) per_channel_formats = !sp->channelformats.empty();
    if (sp->tile_width <= 0 || sp->tile_height <= 0 || sp->tile_depth > 1 || sp->depth > 1)
      return no("not tiled in 2D at MIP level " + std::to_string(l));
    if (sp->x != 0 || sp->y != 0 || sp->width <= 0 || sp->height <= 0)
      return no("its data window does not start at 0, 0");
    if (sp->nchannels < 1 || sp->nchannels > 4) return no(std::to_string(sp->nchannels) + " channels (at most 4)");
    Format fmt;
    if (!format_of(sp->format, fmt))
      return no(std::string("texels of type ") + sp->format.c_str() + " (not uint8, uint16, half or float)");
    if (l > 0 && (fmt != f.format || sp->nchannels != f.channels))
      return no("MIP level " + std::to_string(l) + " has another texel type or channel count");
    f.format = fmt;
    f.channels = sp->nchannels;
    // why powers of two: a texel's tile and its place in it are shifts and masks (make_texture
    // writes 64 x 64 tiles); four integer divisions per probe were a visible cost.
    auto log2_of = [](int n) {
      int k = 0;
      while ((1 << k) < n) ++k;
      return (1 << k) == n ? k : -1;
    };
    Level L;
    L.width = sp->width;
    L.height = sp->height;
    L.tile_width = sp->tile_width;
    L.tile_height = sp->tile_height;
    L.tile_shift_x = log2_of(sp->tile_width);
    L.tile_shift_y = log2_of(sp->tile_height);
    if (L.tile_shift_x < 0 || L.tile_shift_y < 0)
      return no("tiles of " + std::to_string(L.tile_width) + "x" + std::to_string(L.tile_height) +
                " texels (not a power of two; maketx writes 64x64)");
    f.levels.push_back(L);
  }
  // why: the key packs the level in 5 bits and each tile index in 19.
  if (f.levels.empty() || f.levels.size() > 31) return no("no MIP level, or more than 31");
  if (id >= (1u << 20)) return no("more than 2^20 texture files in one render");
  for (Level& L : f.levels) {
    L.scale = std::max(float(L.width) / float(f.levels[0].width), float(L.height) / float(f.levels[0].height));
    if ((L.width + L.tile_width - 1) / L.tile_width >= (1 << 19) ||
        (L.height + L.tile_height - 1) / L.tile_height >= (1 << 19))
      return no("more than 2^19 tiles along a side");
  }
  // The cache keeps a tile in the file's type and with every channel (max_tile_channels is
  // above 4); checked on a real tile rather than assumed, once per layout.
  const uint64_t layout = uint64_t(f.channels) | (uint64_t(f.format) << 8) | (uint64_t(f.levels[0].tile_shift_x) << 16) |
                          (uint64_t(f.levels[0].tile_shift_y) << 24) | (uint64_t(per_channel_formats ? 1 : 0) << 32);
  int known = checks.find(layout);
  if (known < 0) {
    OIIO::ImageCache::Tile* t = ic.get_tile(h, nullptr, 0, 0, 0, 0, 0);
    if (!t) return no("its first tile cannot be read");
    OIIO::TypeDesc type;
    const bool same = ic.tile_pixels(t, type) && ic.tile_roi(t).nchannels() == f.channels &&
                      ic.tile_roi(t).width() == f.levels[0].tile_width && type == ic.tile_format(t);
    Format fmt;
    const bool ok = same && format_of(type, fmt) && fmt == f.format;
    ic.release_tile(t);
    checks.remember(layout, ok);
    known = ok ? 1 : 0;
  }
  if (known == 0) return no("the cache holds its tiles in another layout than the file's");
  out = std::move(f);
  return true;
}

Memo::Memo(OIIO::ImageCache* ic, size_t budget_bytes)
    : ic_(ic), pt_(ic->get_perthread_info()), budget_(budget_bytes) {}

Memo::~Memo() {
  begin();
  for (Slot& s : slots_) release(s);
}

void Memo::release(Slot& s) {
  if (s.tile) ic_->release_tile(s.tile);
  pinned_ -= s.bytes;
  s = Slot{};
}

void Memo::retire(Slot& s) {
  // why 16: a set is one probe or one bicubic lookup, at most 4 x 4 texels, so at most 15
  // of its tiles are held when a 16th needs a slot (the count only guards against a
  // misuse: a caller that never calls begin()).
  if (s.tile && s.set == set_ && held_count_ < 16) {
    held_[held_count_++] = {s.tile, s.bytes};
    s = Slot{};
    return;
  }
  release(s);
}

void Memo::begin() {
  for (int k = 0; k < held_count_; ++k) {
    ic_->release_tile(held_[k].tile);
    pinned_ -= held_[k].bytes;
  }
  held_count_ = 0;
  ++set_;
}

namespace {

size_t texel_bytes(Format f) {
  switch (f) {
    case Format::u8:
      return 1;
    case Format::u16:
    case Format::f16:
      return 2;
    case Format::f32:
      return 4;
  }
  return 4;
}

}  // namespace

const void* Memo::tile(const File& f, int level, int x, int y, int& x0, int& y0, std::string& error) {
  const Level& L = f.levels[size_t(level)];
  const int tx = x >> L.tile_shift_x, ty = y >> L.tile_shift_y;
  const uint64_t key = (uint64_t(f.id) << 43) | (uint64_t(level) << 38) | (uint64_t(tx) << 19) | uint64_t(ty);
  Slot& s = slots_[(key * 0x9E3779B97F4A7C15ull) >> (64 - kSlotBits)];
  if (s.key != key) {
    retire(s);
    const size_t bytes = size_t(L.tile_width) * size_t(L.tile_height) * size_t(f.channels) * texel_bytes(f.format);
    // why all at once: a direct-mapped table has no order to evict by; a budget passed
    // empties it but for the current set's tiles, and the tiles it held stay in the cache,
    // unpinned, for the next reads.
    if (pinned_ + bytes > budget_)
      for (Slot& o : slots_)
        if (o.set != set_) release(o);
    OIIO::ImageCache::Tile* t = ic_->get_tile(f.handle, pt_, 0, level, tx * L.tile_width, ty * L.tile_height, 0);
    if (!t) {
      error = ic_->geterror();
      if (error.empty()) error = "cannot read a tile of a texture";
      return nullptr;
    }
    OIIO::TypeDesc type;
    s.texels = ic_->tile_pixels(t, type);
    s.tile = t;
    s.key = key;
    s.x0 = tx * L.tile_width;
    s.y0 = ty * L.tile_height;
    s.bytes = bytes;
    pinned_ += bytes;
  }
  s.set = set_;
  x0 = s.x0;
  y0 = s.y0;
  return s.texels;
}

namespace {

/// Calls `fn` with the texel format as a compile-time constant (std::integral_constant).
template <class Fn>
void with_format(Format f, Fn&& fn) {
  switch (f) {
    case Format::u8:
      return fn(std::integral_constant<Format, Format::u8>{});
    case Format::u16:
      return fn(std::integral_constant<Format, Format::u16>{});
    case Format::f16:
      return fn(std::integral_constant<Format, Format::f16>{});
    case Format::f32:
      return fn(std::integral_constant<Format, Format::f32>{});
  }
}

/// Calls `fn` with the texel format and a channel count `nc` in [1, 4] as compile-time
/// constants (std::integral_constant). why the channels too: with a run-time count the
/// kernels' channel loops stayed loops (a grey bump reads one channel, an albedo three).
template <class Fn>
void with_layout(Format f, int nc, Fn&& fn) {
  with_format(f, [&](auto F) {
    switch (nc) {
      case 1:
        return fn(F, std::integral_constant<int, 1>{});
      case 2:
        return fn(F, std::integral_constant<int, 2>{});
      case 3:
        return fn(F, std::integral_constant<int, 3>{});
      case 4:
        return fn(F, std::integral_constant<int, 4>{});
      default:
        return;  // why: described files have 1 to 4 channels, lookups ask for 1 or 3
    }
  });
}

/// The bilinear blend of four texels' first `NC` channels (texel k at p[k] + at[k], absent
/// where p[k] is null) and the first channel's derivatives in x and y.
template <Format F, int NC>
void blend(const void* const p[4], const size_t at[4], float fx, float fy, float* v, float& dx, float& dy) {
  float t[4][NC] = {};
  for (int k = 0; k < 4; ++k)
    if (p[k])
      for (int c = 0; c < NC; ++c) t[k][c] = texel(p[k], F, at[k] + size_t(c));
  const float wx0 = 1 - fx, wy0 = 1 - fy;
  for (int c = 0; c < NC; ++c) v[c] = wy0 * (wx0 * t[0][c] + fx * t[1][c]) + fy * (wx0 * t[2][c] + fx * t[3][c]);
  dx = wy0 * (t[1][0] - t[0][0]) + fy * (t[3][0] - t[2][0]);
  dy = wx0 * (t[2][0] - t[0][0]) + fx * (t[3][0] - t[1][0]);
}

/// `blend` of the four texels from `at0` of one tile (`row` values apart), all present: the
/// common case, without the texel pointers' arrays and their tests (the same arithmetic).
template <Format F, int NC>
void blend_tile(const void* q, size_t at0, size_t nch, size_t row, float fx, float fy, float* v, float& dx,
                float& dy) {
  float t[4][NC];
  const size_t at[4] = {at0, at0 + nch, at0 + row, at0 + row + nch};
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < NC; ++c) t[k][c] = texel(q, F, at[k] + size_t(c));
  const float wx0 = 1 - fx, wy0 = 1 - fy;
  for (int c = 0; c < NC; ++c) v[c] = wy0 * (wx0 * t[0][c] + fx * t[1][c]) + fy * (wx0 * t[2][c] + fx * t[3][c]);
  dx = wy0 * (t[1][0] - t[0][0]) + fy * (t[3][0] - t[2][0]);
  dy = wx0 * (t[2][0] - t[0][0]) + fx * (t[3][0] - t[1][0]);
}

/// The k x k texels of `level` from (ix, iy) through the wraps, each from its own tile:
/// texel (i, j) at p[j k + i] + at[j k + i], p null where the wrap is black. False (and
/// `error` set) when a tile cannot be read.
bool gather(const File& f, Memo& memo, Wrap swrap, Wrap twrap, int level, int ix, int iy, int k, const void** p,
            size_t* at, std::string& error) {
  const Level& L = f.levels[size_t(level)];
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      int x = ix + i, y = iy + j;
      if (!wrap(swrap, x, L.width) || !wrap(twrap, y, L.height)) continue;
      int x0 = 0, y0 = 0;
      const void* q = memo.tile(f, level, x, y, x0, y0, error);
      if (!q) return false;
      p[j * k + i] = q;
      at[j * k + i] = texel_index(L, size_t(f.channels), x, y, x0, y0);
    }
  return true;
}

/// Where a bilinear probe of one level at (s, t) reads: its first texel and the fractions.
/// Shared by the files of a joint lookup (their levels are alike: same_levels).
struct ProbeAt {
  int level = 0;
  int ix = 0, iy = 0;
  float fx = 0, fy = 0;
};

ProbeAt probe_at(const File& f, int level, float s, float t) {
  const Level& L = f.levels[size_t(level)];
  const float x = s * float(L.width) - 0.5f, y = t * float(L.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  // why: far outside [0, 1] (or NaN) the integer texel would overflow; such a point is
  // black or the wrap of an edge texel anyway.
  return {level, int(std::clamp(fx0, -1e8f, 1e8f)), int(std::clamp(fy0, -1e8f, 1e8f)), x - fx0, y - fy0};
}

/// One file's bilinear probe at `a`: the first `nc` channels into `v` and the first
/// channel's derivatives in s and t. False (and `error` set) when a tile cannot be read.
bool probe(const File& f, Memo& memo, Wrap swrap, Wrap twrap, const ProbeAt& a, int nc, float* v, float& dvds,
           float& dvdt, std::string& error) {
  memo.begin();  // why: the four texels are read after all their tiles are found
  const int level = a.level, ix = a.ix, iy = a.iy;
  const Level& L = f.levels[size_t(level)];
  const size_t nch = size_t(f.channels);
  float dx = 0, dy = 0;
  if (in_one_tile(L, ix, iy, 2)) {
    // The common case: all four texels inside the level and in one tile (no wrap).
    int x0 = 0, y0 = 0;
    const void* q = memo.tile(f, level, ix, iy, x0, y0, error);
    if (!q) return false;
    const size_t row = size_t(L.tile_width) * nch, at0 = texel_index(L, nch, ix, iy, x0, y0);
    with_layout(f.format, nc,
                [&](auto F, auto NC) { blend_tile<F.value, NC.value>(q, at0, nch, row, a.fx, a.fy, v, dx, dy); });
  } else {
    const void* p[4] = {nullptr, nullptr, nullptr, nullptr};
    size_t at[4] = {0, 0, 0, 0};
    if (!gather(f, memo, swrap, twrap, level, ix, iy, 2, p, at, error)) return false;
    with_layout(f.format, nc, [&](auto F, auto NC) { blend<F.value, NC.value>(p, at, a.fx, a.fy, v, dx, dy); });
  }
  dvds = float(L.width) * dx;
  dvdt = float(L.height) * dy;
  return true;
}

/// The `n` channels asked for from the file's `nc` (a grey file replicated, as
/// gray_to_rgb does; channels a file lacks are 0), and the derivatives if asked.
void finish(const File& f, int n, const float* v, float dvds, float dvdt, float* out, float* dds, float* ddt) {
  const int nc = std::min(n, f.channels);
  for (int c = 0; c < n; ++c) out[c] = f.channels == 1 ? v[0] : (c < nc ? v[c] : 0.0f);
  if (dds) *dds = dvds;
  if (ddt) *ddt = dvdt;
}

bool failed(int n, float* out, float* dds, float* ddt) {
  for (int c = 0; c < n; ++c) out[c] = 0;
  if (dds) *dds = 0;
  if (ddt) *ddt = 0;
  return false;
}

/// Every query of a joint lookup read as failed (0).
bool failed(const Query* q, int nq) {
  for (int k = 0; k < nq; ++k) failed(q[k].n, q[k].out, q[k].dds, q[k].ddt);
  return false;
}

/// Every file of `q` probed at `a` into its results; every query failed (0) when a tile
/// cannot be read.
bool probe_each(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, const ProbeAt& a, std::string& error) {
  for (int k = 0; k < nq; ++k) {
    const File& f = *q[k].file;
    float v[4] = {0, 0, 0, 0}, dvds = 0, dvdt = 0;
    if (!probe(f, memo, swrap, twrap, a, std::min(q[k].n, f.channels), v, dvds, dvdt, error)) return failed(q, nq);
    finish(f, q[k].n, v, dvds, dvdt, q[k].out, q[k].dds, q[k].ddt);
  }
  return true;
}

}  // namespace

bool same_levels(const File& a, const File& b) {
  if (a.levels.size() != b.levels.size()) return false;
  for (size_t i = 0; i < a.levels.size(); ++i) {
    const Level &x = a.levels[i], &y = b.levels[i];
    if (x.width != y.width || x.height != y.height || x.tile_width != y.tile_width || x.tile_height != y.tile_height ||
        x.scale != y.scale)
      return false;
  }
  return true;
}

bool bilinear(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, std::string& error) {
  const File& f = *q[0].file;
  const Level& L0 = f.levels[0];
  const float w0 = float(L0.width), h0 = float(L0.height);
  const float ax = dsdx * w0, ay = dtdx * h0, bx = dsdy * w0, by = dtdy * h0;
  const float w = std::sqrt(std::max(ax * ax + ay * ay, bx * bx + by * by));
  int level = 0;
  const int last = int(f.levels.size()) - 1;
  // A NaN width (a degenerate footprint) stays at the finest level, as `filtered` does.
  while (level < last && w * f.levels[size_t(level)].scale > 1.0f) ++level;
  return probe_each(q, nq, memo, swrap, twrap, probe_at(f, level, s, t), error);
}

bool bilinear(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, int n, float* out, float* dds, float* ddt, std::string& error) {
  const Query q{&f, n, out, dds, ddt};
  return bilinear(&q, 1, memo, swrap, twrap, s, t, dsdx, dtdx, dsdy, dtdy, error);
}

namespace {

/// Uniform cubic B-spline weights of the four texels around a fraction `x` in [0, 1), and
/// their derivatives in x.
void bspline(float x, float w[4], float dw[4]) {
  const float x2 = x * x, x3 = x2 * x, o = 1 - x;
  w[0] = o * o * o / 6;
  w[1] = (3 * x3 - 6 * x2 + 4) / 6;
  w[2] = (-3 * x3 + 3 * x2 + 3 * x + 1) / 6;
  w[3] = x3 / 6;
  dw[0] = -0.5f * o * o;
  dw[1] = 1.5f * x2 - 2 * x;
  dw[2] = -1.5f * x2 + x + 0.5f;
  dw[3] = 0.5f * x2;
}

template <Format F, int NC>
void cubic_sum(const void* const p[16], const size_t at[16], const float wx[4], const float wy[4],
               const float dwx[4], const float dwy[4], float* v, float& dx, float& dy) {
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const int k = j * 4 + i;
      if (!p[k]) continue;
      const float w = wx[i] * wy[j];
      const float t0 = texel(p[k], F, at[k]);
      v[0] += w * t0;
      for (int c = 1; c < NC; ++c) v[c] += w * texel(p[k], F, at[k] + size_t(c));
      dx += dwx[i] * wy[j] * t0;
      dy += wx[i] * dwy[j] * t0;
    }
}

}  // namespace

namespace {

/// One file's B-spline of the 4 x 4 texels of level 0 from (ix, iy) with the weights of
/// both axes (and their derivatives): the first `n` channels asked (Query).
bool cubic(const Query& q, Memo& memo, Wrap swrap, Wrap twrap, int ix, int iy, const float wx[4], const float wy[4],
           const float dwx[4], const float dwy[4], std::string& error) {
  const File& f = *q.file;
  const int n = q.n;
  memo.begin();  // why: the 16 texels are read after all their tiles are found
  const Level& L = f.levels[0];
  const size_t nch = size_t(f.channels);
  const int nc = std::min(n, f.channels);
  float v[4] = {0, 0, 0, 0}, dx = 0, dy = 0;
  if (in_one_tile(L, ix, iy, 4)) {
    // The common case: all 16 texels in one tile, summed row by row (separably).
    int x0 = 0, y0 = 0;
    const void* p = memo.tile(f, 0, ix, iy, x0, y0, error);
    if (!p) return false;
    const size_t row = size_t(L.tile_width) * nch, first = texel_index(L, nch, ix, iy, x0, y0);
    with_layout(f.format, nc, [&](auto F, auto NC) {
      for (int j = 0; j < 4; ++j) {
        const size_t r = first + size_t(j) * row;
        float sum[4] = {0, 0, 0, 0}, dsum = 0;
        for (int i = 0; i < 4; ++i) {
          const size_t at_i = r + size_t(i) * nch;
          const float t0 = texel(p, F.value, at_i);
          sum[0] += wx[i] * t0;
          dsum += dwx[i] * t0;
          for (int c = 1; c < NC.value; ++c) sum[c] += wx[i] * texel(p, F.value, at_i + size_t(c));
        }
        for (int c = 0; c < NC.value; ++c) v[c] += wy[j] * sum[c];
        dx += wy[j] * dsum;
        dy += dwy[j] * sum[0];
      }
    });
  } else {
    // Across tiles or edges: each texel through its own tile and the wraps.
    const void* p[16] = {};
    size_t at[16] = {};
    if (!gather(f, memo, swrap, twrap, 0, ix, iy, 4, p, at, error)) return false;
    with_layout(f.format, nc,
                [&](auto F, auto NC) { cubic_sum<F.value, NC.value>(p, at, wx, wy, dwx, dwy, v, dx, dy); });
  }
  finish(f, n, v, float(L.width) * dx, float(L.height) * dy, q.out, q.dds, q.ddt);
  return true;
}

}  // namespace

bool bicubic(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, std::string& error) {
  const Level& L = q[0].file->levels[0];
  const float x = s * float(L.width) - 0.5f, y = t * float(L.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const int ix = int(std::clamp(fx0, -1e8f, 1e8f)) - 1, iy = int(std::clamp(fy0, -1e8f, 1e8f)) - 1;
  float wx[4], wy[4], dwx[4], dwy[4];
  bspline(x - fx0, wx, dwx);
  bspline(y - fy0, wy, dwy);
  for (int k = 0; k < nq; ++k)
    if (!cubic(q[k], memo, swrap, twrap, ix, iy, wx, wy, dwx, dwy, error)) return failed(q, nq);
  return true;
}

bool bicubic(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, int n, float* out, float* dds,
             float* ddt, std::string& error) {
  const Query q{&f, n, out, dds, ddt};
  return bicubic(&q, 1, memo, swrap, twrap, s, t, error);
}

bool filtered(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, std::string& error) {
  // why: a degenerate footprint (NaN or infinite derivatives) would place the probes at
  // NaN; it reads as a point, and one longer than a million repeats of the texture as that.
  auto sane = [](float& d) { d = std::isfinite(d) ? std::clamp(d, -1e6f, 1e6f) : 0.0f; };
  if (!(std::isfinite(dsdx) && std::isfinite(dtdx) && std::isfinite(dsdy) && std::isfinite(dtdy)))
    dsdx = dtdx = dsdy = dtdy = 0;
  sane(dsdx), sane(dtdx), sane(dsdy), sane(dtdy);
  const File& f = *q[0].file;
  const Level& L0 = f.levels[0];
  const float w0 = float(L0.width), h0 = float(L0.height);
  const float ax = dsdx * w0, ay = dtdx * h0, bx = dsdy * w0, by = dtdy * h0;
  const float la2 = ax * ax + ay * ay, lb2 = bx * bx + by * by;
  if (la2 <= 1 && lb2 <= 1) {
    // Both axes within a texel of the finest level: what the general case below computes
    // then (level 0 alone, one probe at (s, t)), without its set-up (a third of such a
    // lookup's time alone in a loop).
    return probe_each(q, nq, memo, swrap, twrap, probe_at(f, 0, s, t), error);
  }
  // The major axis (in s, t and in texels of the finest level) and the footprint's width
  // across it (the parallelogram's area over the major axis' length).
  const bool a_major = la2 >= lb2;
  const float ms = a_major ? dsdx : dsdy, mt = a_major ? dtdx : dtdy;
  const float major = std::sqrt(a_major ? la2 : lb2);
  float minor = major > 0 ? std::abs(ax * by - ay * bx) / major : 0.0f;
  minor = std::max(minor, major / kMaxAnisotropy);
  // Levels: lod 0 while the width is under a texel, else log2 of it, blended between the
  // two levels around it.
  const int last = int(f.levels.size()) - 1;
  const float lod = minor > 1 ? std::log2(minor) : 0.0f;
  int l0 = std::min(int(lod), last);
  const float blend1 = l0 < last ? lod - float(l0) : 0.0f;
  const int l1 = std::min(l0 + 1, last);
  // Probes along the major axis, a texel of the finer level (or the width) apart.
  const int probes = std::clamp(int(std::ceil(major / std::max(minor, 1.0f))), 1, int(kMaxAnisotropy));
  float sum[kMaxJoint][4] = {}, sds[kMaxJoint] = {}, sdt[kMaxJoint] = {};
  for (int i = 0; i < probes; ++i) {
    const float k = (float(i) + 0.5f) / float(probes) - 0.5f;
    const float ps = s + k * ms, pt = t + k * mt;
    for (int j = 0; j < (blend1 > 0 ? 2 : 1); ++j) {
      const float w = j == 0 ? 1.0f - blend1 : blend1;
      const ProbeAt a = probe_at(f, j == 0 ? l0 : l1, ps, pt);
      for (int e = 0; e < nq; ++e) {
        const File& fe = *q[e].file;
        const int nc = std::min(q[e].n, fe.channels);
        float v[4] = {0, 0, 0, 0}, dvds = 0, dvdt = 0;
        if (!probe(fe, memo, swrap, twrap, a, nc, v, dvds, dvdt, error)) return failed(q, nq);
        for (int c = 0; c < nc; ++c) sum[e][c] += w * v[c];
        sds[e] += w * dvds;
        sdt[e] += w * dvdt;
      }
    }
  }
  const float inv = 1.0f / float(probes);
  for (int e = 0; e < nq; ++e) {
    for (float& x : sum[e]) x *= inv;
    finish(*q[e].file, q[e].n, sum[e], sds[e] * inv, sdt[e] * inv, q[e].out, q[e].dds, q[e].ddt);
  }
  return true;
}

bool filtered(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, int n, float* out, float* dds, float* ddt, std::string& error) {
  const Query q{&f, n, out, dds, ddt};
  return filtered(&q, 1, memo, swrap, twrap, s, t, dsdx, dtdx, dsdy, dtdy, error);
}

}  // namespace dermis::texture_tiles
