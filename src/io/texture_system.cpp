#include "src/io/texture_system.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/texture.h>
#include <OpenImageIO/ustring.h>

#include <algorithm>
#include <cctype>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "src/core/error.h"
#include "src/io/texture_cache.h"
#include "src/io/texture_tiles.h"

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace dermis {

std::string default_texture_cache_dir() {
  if (const char* d = std::getenv("DERMIS_TEXTURE_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "dermis" / "textures").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "dermis" / "textures").string();
  std::error_code ec;
  fs::path tmp = fs::temp_directory_path(ec);
  return ((ec ? fs::path("/tmp") : tmp) / "dermis-textures").string();
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Lookup counters, one cache line per slot: each of the first kSlots threads owns a slot
/// and adds to it with a plain load and store (a locked add at every lookup cost 0.8 % of
/// a textured render); later threads share one more slot through an atomic add. Exact
/// either way; total() may be read while lookups run.
class LookupCounter {
 public:
  void add() {
    const unsigned k = slot();
    if (k < kSlots) {
      std::atomic<uint64_t>& n = slots_[k].n;
      n.store(n.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } else {
      slots_[kSlots].n.fetch_add(1, std::memory_order_relaxed);
    }
  }
  uint64_t total() const {
    uint64_t s = 0;
    for (const Slot& x : slots_) s += x.n.load(std::memory_order_relaxed);
    return s;
  }

 private:
  static constexpr unsigned kSlots = 64;
  struct alignas(64) Slot {
    std::atomic<uint64_t> n{0};
  };
  /// This thread's number, the same for every counter (a thread keeps it for its life).
  static unsigned slot() {
    static std::atomic<unsigned> next{0};
    thread_local unsigned mine = std::min(next.fetch_add(1, std::memory_order_relaxed), kSlots);
    return mine;
  }
  std::array<Slot, kSlots + 1> slots_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// The scene-referred colour spaces of a config, each with its first alias ("srgb_texture
/// (sRGB - Texture)"), for error messages.
std::vector<std::string> colour_space_names(const OCIO::Config& config) {
  std::vector<std::string> names;
  const int n = config.getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_SCENE, OCIO::COLORSPACE_ACTIVE);
  for (int i = 0; i < n; ++i) {
    const char* name = config.getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_SCENE, OCIO::COLORSPACE_ACTIVE, i);
    OCIO::ConstColorSpaceRcPtr cs = config.getColorSpace(name);
    std::string entry = name;
    if (cs && cs->getNumAliases() > 0) entry += std::string(" (") + cs->getAlias(0) + ")";
    names.push_back(entry);
  }
  return names;
}

/// Edit distance, case-insensitive (for the nearest-name hint).
size_t distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      const bool same = std::tolower((unsigned char)a[i - 1]) == std::tolower((unsigned char)b[j - 1]);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// " (did you mean \"X\"?)" for the name or alias nearest to `wrong`, if it is near.
std::string nearest_hint(const OCIO::Config& config, const std::string& wrong) {
  std::string best;
  size_t best_d = std::max<size_t>(3, wrong.size() / 3) + 1;
  const int n = config.getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ACTIVE);
  for (int i = 0; i < n; ++i) {
    const char* name = config.getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ACTIVE, i);
    OCIO::ConstColorSpaceRcPtr cs = config.getColorSpace(name);
    std::vector<std::string> all{name};
    for (size_t k = 0; cs && k < cs->getNumAliases(); ++k) all.push_back(cs->getAlias(k));
    for (const std::string& c : all)
      if (size_t d = distance(wrong, c); d < best_d) best_d = d, best = c;
  }
  return best.empty() ? "" : " (did you mean \"" + best + "\"?)";
}

const char* wrap_name(TextureWrap w) {
  switch (w) {
    case TextureWrap::Periodic:
      return "periodic";
    case TextureWrap::Clamp:
      return "clamp";
    case TextureWrap::Black:
      return "black";
    case TextureWrap::Mirror:
      return "mirror";
  }
  return "periodic";
}

OIIO::TextureOpt::Wrap oiio_wrap(TextureWrap w, bool udim) {
  switch (w) {
    case TextureWrap::Periodic:
      // why: tiles of a UDIM set do not repeat; filtering at a tile's edge must not reach
      // across to its opposite side.
      return udim ? OIIO::TextureOpt::WrapClamp : OIIO::TextureOpt::WrapPeriodic;
    case TextureWrap::Clamp:
      return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Black:
      return OIIO::TextureOpt::WrapBlack;
    case TextureWrap::Mirror:
      return OIIO::TextureOpt::WrapMirror;
  }
  return OIIO::TextureOpt::WrapPeriodic;
}

texture_tiles::Wrap tiles_wrap(TextureWrap w, bool udim) {
  switch (oiio_wrap(w, udim)) {
    case OIIO::TextureOpt::WrapBlack:
      return texture_tiles::Wrap::black;
    case OIIO::TextureOpt::WrapClamp:
      return texture_tiles::Wrap::clamp;
    case OIIO::TextureOpt::WrapMirror:
      return texture_tiles::Wrap::mirror;
    default:
      return texture_tiles::Wrap::periodic;
  }
}

/// The files of a texture path: itself, or each existing tile of a UDIM pattern with its
/// tile number (1001 + u + 10 v), in tile order.
std::vector<std::pair<int, std::string>> texture_files(const std::string& path) {
  const size_t at = path.find("<UDIM>");
  if (at == std::string::npos) return {{0, path}};
  const fs::path file(path);
  const std::string name = file.filename().string();
  const size_t k = name.find("<UDIM>");
  const std::string prefix = name.substr(0, k), suffix = name.substr(k + 6);
  std::vector<std::pair<int, std::string>> tiles;
  std::error_code ec;
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() != prefix.size() + 4 + suffix.size() || n.compare(0, prefix.size(), prefix) != 0 ||
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = n.substr(prefix.size(), 4);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const int tile = std::stoi(digits);
    std::error_code fec;
    if (tile >= 1001 && it->is_regular_file(fec)) tiles.emplace_back(tile, it->path().string());
  }
  std::sort(tiles.begin(), tiles.end());
  return tiles;
}

/// "Peak cache memory : 12.5 MB" in OpenImageIO's statistics report, in bytes (0 if absent).
int64_t peak_cache_memory(const std::string& report) {
  const size_t at = report.find("Peak cache memory");
  if (at == std::string::npos) return 0;
  const size_t colon = report.find(':', at);
  if (colon == std::string::npos) return 0;
  char* end = nullptr;
  const double v = std::strtod(report.c_str() + colon + 1, &end);
  while (end && *end == ' ') ++end;
  double unit = 1;
  if (end && (*end == 'K' || *end == 'k')) unit = 1024.0;
  if (end && *end == 'M') unit = 1024.0 * 1024.0;
  if (end && *end == 'G') unit = 1024.0 * 1024.0 * 1024.0;
  return int64_t(v * unit);
}

uint64_t next_system_id() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

struct TextureSystem::Impl : std::enable_shared_from_this<TextureSystem::Impl> {
  /// Which system this is, for the per-thread Perthread cache (an address can be reused).
  const uint64_t id = next_system_id();
  TextureSystemOptions options;
  OIIO::TextureSystem* ts = nullptr;
  OIIO::ImageCache* ic = nullptr;  ///< ts's own cache, whose tiles the lookups read directly
  OCIO::ConstConfigRcPtr config;
  std::string working;  ///< canonical name of the working space
  LookupCounter lookups;
  std::atomic<uint64_t> lookup_errors{0};
  mutable std::mutex mutex;  ///< guards the maps, the counters below and first_error
  std::string first_error;
  std::map<std::string, std::shared_ptr<const Texture>> opened;
  std::map<std::string, std::string> resolved;  ///< (file, conversion) -> file the TS reads
  TextureStats counts;
  uint32_t next_file_id = 0;  ///< ids of the files described for texture_tiles
  texture_tiles::LayoutChecks layout_checks;  ///< which layouts the cache keeps as the files do
  /// Each thread's pinned tiles (texture_tiles::Memo), released before the cache goes.
  std::map<std::thread::id, std::unique_ptr<texture_tiles::Memo>> memos;

  ~Impl() {
    memos.clear();
    if (ts) OIIO::TextureSystem::destroy(ts);
  }

  /// What one thread's memo may keep pinned: a quarter of the cache's bound shared by the
  /// machine's hardware threads (pinned tiles cannot be evicted, so their sum must stay
  /// well inside the bound that OpenImageIO keeps for the rest).
  size_t pin_budget_bytes() const {
    const size_t threads = std::max(1u, std::thread::hardware_concurrency());
    return size_t(std::max(options.cache_mb, 1)) * (size_t(1) << 20) / (4 * threads);
  }

  /// The calling thread's memo, made on first use (under the mutex), and adopted by this
  /// thread (whose id may be a dead thread's: its OpenImageIO per-thread record is gone).
  texture_tiles::Memo* memo_of_this_thread() {
    std::lock_guard<std::mutex> lock(mutex);
    auto& m = memos[std::this_thread::get_id()];
    if (!m) m = std::make_unique<texture_tiles::Memo>(ic, pin_budget_bytes());
    m->adopt();
    return m.get();
  }

  void record_error(const std::string& msg) {
    lookup_errors.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(mutex);
    if (first_error.empty()) first_error = msg.empty() ? "texture lookup failed" : msg;
  }

  /// How the texels of one file reach the working space.
  struct Plan {
    std::string space;                 ///< colour space name (as given, or the default chosen)
    bool data = false;                 ///< raw: never converted
    OCIO::ConstCPUProcessorRcPtr cpu;  ///< null = no conversion
    std::string cache_id;              ///< identifies the conversion in the cache key
  };

  /// The colour space of a file. Throws Error at `loc`/colorspace (or at `loc` for a
  /// default this config lacks).
  Plan plan(const TextureDesc& d, const texture_cache::FileInfo& info, const std::string& file);
  /// The file the TextureSystem reads for one source file (the source itself, or its
  /// conversion in the cache, made here if missing).
  std::string resolve(const TextureDesc& d, const std::string& file);
  std::shared_ptr<const Texture> open(const TextureDesc& d);
};

namespace {

/// One image texture (a file or a UDIM set) as the renderer samples it.
class OiioTexture final : public Texture {
 public:
  OiioTexture(std::shared_ptr<TextureSystem::Impl> sys, std::vector<OIIO::TextureSystem::TextureHandle*> tiles,
              std::vector<std::array<float, 2>> sizes, std::vector<texture_tiles::File> files, bool udim,
              TextureWrap wrap)
      : sys_(std::move(sys)),
        tiles_(std::move(tiles)),
        sizes_(std::move(sizes)),
        files_(std::move(files)),
        udim_(udim),
        wrap_(tiles_wrap(wrap, udim)) {
    magnified_.swrap = magnified_.twrap = oiio_wrap(wrap, udim);
    minified_ = magnified_;
    minified_.interpmode = OIIO::TextureOpt::InterpBilinear;
    coarse_ = minified_;
    coarse_.mipmode = OIIO::TextureOpt::MipModeOneLevel;
    rows_ = udim_ ? int(tiles_.size() / 10) : 1;
  }

  // why: the system replicates a one-channel file to grey (gray_to_rgb), so a colour
  // lookup asks for three channels whatever each tile holds.
  Rgb rgb(const TextureContext& ctx) const override {
    float r[3] = {0, 0, 0};
    lookup(ctx, 3, r);
    return Rgb(r[0], r[1], r[2]);
  }
  float scalar(const TextureContext& ctx) const override {
    float v = 0;
    lookup(ctx, 1, &v);
    return v;
  }
  // why: OpenImageIO filters the derivatives with the value, so a bump costs one lookup
  // instead of three; ds/du = 1 and dt/dv = -1 (t = 1 - v, also within a UDIM tile).
  float scalar_gradient(const TextureContext& ctx, Vec2, Vec2& grad) const override {
    float v = 0, dvds = 0, dvdt = 0;
    lookup(ctx, 1, &v, &dvds, &dvdt);
    grad = {dvds, -dvdt};
    return v;
  }

  // why alike: the UDIM tile, the kernel, the MIP level, the texel positions and the
  // weights are then one computation for every file of the lookup (about half of a coarse
  // lookup's time in a render went to that work and to the call around it).
  bool joins(const Texture& other) const override {
    const auto* o = dynamic_cast<const OiioTexture*>(&other);
    if (!o || o->sys_ != sys_ || o->udim_ != udim_ || o->rows_ != rows_ || o->wrap_ != wrap_ ||
        o->tiles_.size() != tiles_.size())
      return false;
    for (size_t i = 0; i < tiles_.size(); ++i) {
      if (!tiles_[i] != !o->tiles_[i]) return false;
      if (!tiles_[i]) continue;
      if (!files_[i].handle || !o->files_[i].handle || sizes_[i] != o->sizes_[i] ||
          !texture_tiles::same_levels(files_[i], o->files_[i]))
        return false;
    }
    return true;
  }

  void lookup_joint(const TextureContext& ctx, const TextureRequest* r, int n) const override {
    if (n > texture_tiles::kMaxJoint) {
      Texture::lookup_joint(ctx, r, n);
      return;
    }
    for (int k = 0; k < n; ++k) sys_->lookups.add();
    float dds[texture_tiles::kMaxJoint], ddt[texture_tiles::kMaxJoint];
    if (!joint(ctx, r, n, dds, ddt)) {
      // Outside every tile, or at a non-finite uv: black, as lookup() leaves it.
      for (int k = 0; k < n; ++k) {
        for (int c = 0; c < r[k].channels; ++c) r[k].out[c] = 0;
        dds[k] = ddt[k] = 0;
      }
    }
    for (int k = 0; k < n; ++k)
      if (r[k].grad) *r[k].grad = {dds[k], -ddt[k]};
  }

 private:
  /// Where a uv reads: the UDIM tile (0 for a single file) and OpenImageIO's (s, t) within
  /// it. False where the texture is black without a lookup: a non-finite uv, a uv outside
  /// every tile, an unpainted tile.
  bool locate(Vec2 uv, size_t& tile, float& s, float& t) const {
    const float u = uv.x, v = uv.y;
    if (!std::isfinite(u) || !std::isfinite(v)) return false;
    tile = 0;
    s = u, t = 1.0f - v;  // OIIO's t runs top-down; OBJ's v runs up
    if (udim_) {
      // Mari tiles: 1001 + floor(u) + 10 floor(v), u in [0, 10), v >= 0; outside any
      // tile (or in an unpainted one) the texture is black.
      if (!(u >= 0 && u < 10 && v >= 0 && v < float(rows_))) return false;
      const int iu = int(u), iv = int(v);
      tile = size_t(iu + 10 * iv);
      s = u - float(iu);
      t = 1.0f - (v - float(iv));
    }
    return tiles_[tile] != nullptr;
  }

  /// The kernel the context asks for (coarse, magnified or minified: TextureFilter), over
  /// the files of `q` (`tile`'s of this texture or of textures joined to it), one error
  /// recorded per file when a tile cannot be read; `memo` is the calling thread's.
  void filter(const TextureContext& ctx, size_t tile, float s, float t, const texture_tiles::Query* q, int n,
              texture_tiles::Memo& memo) const {
    const bool coarse = ctx.filter == TextureFilter::coarse, large = !coarse && magnified(ctx, sizes_[tile]);
    std::string err;
    const bool ok =
        coarse  ? texture_tiles::bilinear(q, n, memo, wrap_, wrap_, s, t, ctx.duvdx.x, -ctx.duvdx.y, ctx.duvdy.x,
                                          -ctx.duvdy.y, err)
        : large ? texture_tiles::bicubic(q, n, memo, wrap_, wrap_, s, t, err)
                : texture_tiles::filtered(q, n, memo, wrap_, wrap_, s, t, ctx.duvdx.x, -ctx.duvdx.y, ctx.duvdy.x,
                                          -ctx.duvdy.y, err);
    if (!ok)
      for (int k = 0; k < n; ++k) sys_->record_error(err);
  }

  /// lookup_joint's lookups: the textures of `r` (joined to this one) into their requests'
  /// values and dds, ddt. False when the uv reads black without a lookup.
  bool joint(const TextureContext& ctx, const TextureRequest* r, int n, float* dds, float* ddt) const {
    size_t tile;
    float s, t;
    if (!locate(ctx.uv, tile, s, t)) return false;
    texture_tiles::Query q[texture_tiles::kMaxJoint];
    for (int k = 0; k < n; ++k) {
      const auto& tex = static_cast<const OiioTexture&>(*r[k].texture);
      dds[k] = ddt[k] = 0;
      q[k] = {&tex.files_[tile], r[k].channels, r[k].out, r[k].grad ? &dds[k] : nullptr, r[k].grad ? &ddt[k] : nullptr};
    }
    filter(ctx, tile, s, t, q, n, *perthread(*sys_).memo);
    return true;
  }

  void lookup(const TextureContext& ctx, int n, float* out, float* dds = nullptr, float* ddt = nullptr) const {
    sys_->lookups.add();
    size_t tile;
    float s, t;
    if (!locate(ctx.uv, tile, s, t)) return;
    const PerThread& pt = perthread(*sys_);
    const texture_tiles::File& file = files_[tile];
    if (file.handle) {
      const texture_tiles::Query q{&file, n, out, dds, ddt};
      filter(ctx, tile, s, t, &q, 1, *pt.memo);
      return;
    }
    const bool coarse = ctx.filter == TextureFilter::coarse, large = !coarse && magnified(ctx, sizes_[tile]);
    OIIO::TextureOpt opt = coarse ? coarse_ : large ? magnified_ : minified_;
    OIIO::TextureSystem* ts = sys_->ts;
    if (!ts->texture(tiles_[tile], pt.ts, opt, s, t, ctx.duvdx.x, -ctx.duvdx.y, ctx.duvdy.x, -ctx.duvdy.y, n, out, dds, ddt)) {
      for (int i = 0; i < n; ++i) out[i] = 0;
      if (dds) *dds = 0;
      if (ddt) *ddt = 0;
      sys_->record_error(ts->geterror());
    }
  }

  struct PerThread {
    uint64_t id = 0;
    OIIO::TextureSystem::Perthread* ts = nullptr;
    texture_tiles::Memo* memo = nullptr;
  };
  /// The calling thread's Perthread and tile memo of `sys`, remembered per thread:
  /// get_perthread_info finds the former through a thread-specific pointer (boost's), 0.7 %
  /// of a textured render when asked at every lookup. Keyed by the system's id, never by
  /// its address (an id is never reused, so a stale entry is never read).
  static const PerThread& perthread(TextureSystem::Impl& sys) {
    static thread_local PerThread c;
    if (c.id != sys.id) c = {sys.id, sys.ts->get_perthread_info(), sys.memo_of_this_thread()};
    return c;
  }

  /// True when the footprint's larger axis is narrower than a quarter of a texel of the
  /// finest level (`size`: its width and height). The footprint is a fraction of the pixel
  /// (1/sqrt(spp), at least 1/8: src/render/integrator.h), so this is where a texel spans
  /// about a pixel or more and its shape can show.
  static bool magnified(const TextureContext& ctx, const std::array<float, 2>& size) {
    const float du = std::max(std::abs(ctx.duvdx.x), std::abs(ctx.duvdy.x)) * size[0];
    const float dv = std::max(std::abs(ctx.duvdx.y), std::abs(ctx.duvdy.y)) * size[1];
    return std::max(du, dv) < kMagnifiedTexels;
  }
  static constexpr float kMagnifiedTexels = 0.25f;

  std::shared_ptr<TextureSystem::Impl> sys_;
  std::vector<OIIO::TextureSystem::TextureHandle*> tiles_;  ///< [0] or the UDIM table (10 per row)
  std::vector<std::array<float, 2>> sizes_;                 ///< each tile's finest level, texels
  std::vector<texture_tiles::File> files_;  ///< each tile as texture_tiles reads it (no handle: through ts)
  bool udim_;
  texture_tiles::Wrap wrap_;
  int rows_;
  // For a file texture_tiles cannot read. why smart bicubic only where magnified: its
  // curvature shows only where texels are larger than the footprint.
  OIIO::TextureOpt magnified_;  ///< fine, magnified: OIIO's defaults (smart bicubic, anisotropic MIP)
  OIIO::TextureOpt minified_;   ///< fine, minified: bilinear, anisotropic MIP
  OIIO::TextureOpt coarse_;     ///< TextureFilter::coarse: bilinear, one MIP level
};

}  // namespace

TextureSystem::Impl::Plan TextureSystem::Impl::plan(const TextureDesc& d, const texture_cache::FileInfo& info,
                                                    const std::string& file) {
  Plan p;
  const std::string& shot = options.shot_file;
  OCIO::ConstColorSpaceRcPtr cs;
  if (!d.colorspace.empty()) {
    p.space = d.colorspace;
    cs = config->getColorSpace(d.colorspace.c_str());  // also resolves roles and aliases
    if (!cs)
      throw Error(shot, d.location + "/colorspace",
                  "unknown colour space \"" + d.colorspace + "\"" + nearest_hint(*config, d.colorspace) +
                      " in OCIO config " + options.ocio_config + " (have: " + join(colour_space_names(*config)) + ")");
  } else if (d.data) {
    // Heights, roughness, scales: numbers, not colours.
    p.space = "Raw";
    p.data = true;
    return p;
  } else {
    // By file type: integer texels are sRGB-encoded paint, float texels scene-linear.
    const std::vector<const char*> candidates =
        info.is_float
            ? std::vector<const char*>{"lin_rec709", "Linear Rec.709 (sRGB)", "Utility - Linear - sRGB", "scene_linear"}
            : std::vector<const char*>{"sRGB - Texture", "srgb_texture", "Utility - sRGB - Texture", "texture_paint"};
    for (const char* c : candidates)
      if ((cs = config->getColorSpace(c))) {
        p.space = c;
        break;
      }
    if (!cs)
      throw Error(shot, d.location,
                  std::string("the OCIO config ") + options.ocio_config + " has no colour space for " +
                      (info.is_float ? "float" : "8-bit") + " texture " + file + " (looked for " + candidates[0] +
                      "): set \"colorspace\"");
  }
  if (cs->isData()) {
    p.data = true;
    return p;
  }
  try {
    OCIO::ConstProcessorRcPtr proc = config->getProcessor(cs->getName(), working.c_str());
    if (proc->isNoOp()) return p;
    p.cpu = proc->getDefaultCPUProcessor();
    p.cache_id = std::string(cs->getName()) + ">" + working + ":" + proc->getCacheID();
  } catch (const OCIO::Exception& e) {
    throw Error(shot, d.location + "/colorspace",
                "cannot convert colour space \"" + p.space + "\" to the working space " + working + ": " + e.what());
  }
  return p;
}

std::string TextureSystem::Impl::resolve(const TextureDesc& d, const std::string& file) {
  const std::string& shot = options.shot_file;
  const std::string at = d.location + "/texture";
  std::string err;
  const auto info = texture_cache::inspect(file, err);
  if (!info) throw Error(shot, at, "cannot read texture \"" + file + "\": " + err);
  const Plan p = plan(d, *info, file);
  const int channels = info->channels >= 3 ? 3 : 1;
  std::lock_guard<std::mutex> lock(mutex);
  if (!p.cpu && info->tiled_mipmapped && info->channels <= 4) {
    // why: counted once per file, however many textures (wraps, uses) read it.
    if (resolved.emplace("direct|" + file, file).second) {
      ++counts.files;
      ++counts.direct;
    }
    return file;
  }
  // Cache key: the bytes of the file and everything the conversion depends on.
  const auto t0 = Clock::now();
  const auto content = texture_cache::fingerprint_file(file, err);
  counts.hash_seconds += seconds_since(t0);
  if (!content) throw Error(shot, at, "cannot read texture \"" + file + "\": " + err);
  const bool store_half = p.cpu && !info->is_float;
  const std::string key =
      texture_cache::fingerprint_text("dermis-tx-1|" + *content + "|" + (p.cpu ? p.cache_id : std::string("none")) +
                                      "|" + std::to_string(channels) + "|" + (store_half ? "half" : "native"));
  if (auto it = resolved.find(key); it != resolved.end()) return it->second;
  ++counts.files;
  const std::string out = (fs::path(options.cache_dir) / (key + ".tx")).string();
  std::error_code ec;
  std::string probe_err;
  if (fs::exists(out, ec) && texture_cache::inspect(out, probe_err)) {
    ++counts.cache_hits;
  } else {
    texture_cache::Conversion c;
    c.source = file;
    c.output = out;
    c.channels = channels;
    c.store_half = store_half;
    if (p.cpu) {
      OCIO::ConstCPUProcessorRcPtr cpu = p.cpu;
      c.convert_rgb = [cpu](float* rgb, long n) {
        OCIO::PackedImageDesc img(rgb, n, 1, 3);
        cpu->apply(img);
      };
    }
    c.metadata = {
        {"dermis:source", file}, {"dermis:source_colorspace", p.space}, {"oiio:ColorSpace", p.cpu ? working : p.space}};
    const auto t1 = Clock::now();
    if (!texture_cache::convert(c, err)) throw Error(shot, at, "cannot read texture \"" + file + "\": " + err);
    counts.convert_seconds += seconds_since(t1);
    ++counts.converted;
  }
  resolved.emplace(key, out);
  return out;
}

std::shared_ptr<const Texture> TextureSystem::Impl::open(const TextureDesc& d) {
  if (d.kind != TextureDesc::Kind::Image)
    throw Error(options.shot_file, d.location, "not an image texture (procedural textures are built by the renderer)");
  const std::string key = d.path + "|" + d.colorspace + "|" + wrap_name(d.wrap) + "|" + (d.data ? "data" : "colour");
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = opened.find(key); it != opened.end()) return it->second;
  }
  const bool udim = d.path.find("<UDIM>") != std::string::npos;
  const auto files = texture_files(d.path);
  if (files.empty())
    throw Error(options.shot_file, d.location + "/texture", "no tile of the UDIM texture \"" + d.path + "\" exists");
  std::vector<OIIO::TextureSystem::TextureHandle*> handles;
  std::vector<std::array<float, 2>> sizes;
  std::vector<texture_tiles::File> described;
  if (udim) handles.assign(size_t(10 * ((files.back().first - 1001) / 10 + 1)), nullptr);
  sizes.assign(std::max<size_t>(handles.size(), 1), {1, 1});
  described.resize(sizes.size());
  for (const auto& [tile, file] : files) {
    const std::string used = resolve(d, file);
    OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(OIIO::ustring(used));
    OIIO::ImageSpec spec;
    if (!h || !ts->get_imagespec(h, nullptr, 0, spec))
      throw Error(options.shot_file, d.location + "/texture",
                  "cannot read texture \"" + file + "\": " + ts->geterror());
    const size_t at = udim ? size_t(tile - 1001) : 0;
    if (udim)
      handles[at] = h;
    else
      handles.push_back(h);
    sizes[at] = {float(std::max(spec.width, 1)), float(std::max(spec.height, 1))};
    uint32_t id;
    {
      std::lock_guard<std::mutex> lock(mutex);
      id = next_file_id++;
    }
    // A layout texture_tiles cannot read keeps OIIO's filter (the handle stays null).
    if (std::string why; !texture_tiles::describe(*ic, used, id, layout_checks, described[at], why)) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counts.oiio_filtered;
      if (counts.oiio_filtered_notes.size() < 8) counts.oiio_filtered_notes.push_back(file + ": " + why);
    }
  }
  auto tex = std::make_shared<OiioTexture>(shared_from_this(), std::move(handles), std::move(sizes),
                                           std::move(described), udim, d.wrap);
  std::lock_guard<std::mutex> lock(mutex);
  opened.emplace(key, tex);
  return tex;
}

TextureSystem::TextureSystem(TextureSystemOptions options) : impl_(std::make_shared<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  if (m.options.cache_dir.empty()) m.options.cache_dir = default_texture_cache_dir();
  try {
    m.config = OCIO::Config::CreateFromFile(m.options.ocio_config.c_str());
  } catch (const OCIO::Exception& e) {
    throw Error(m.options.ocio_config, "", std::string("cannot load OCIO config: ") + e.what());
  }
  OCIO::ConstColorSpaceRcPtr w = m.config->getColorSpace(m.options.working_space.c_str());
  if (!w) throw Error(m.options.ocio_config, "", "unknown working colour space \"" + m.options.working_space + "\"");
  m.working = w->getName();
  // A private system: its tile cache bound is this render's alone.
  m.ts = OIIO::TextureSystem::create(false);
  m.ic = m.ts->imagecache();
  m.ts->attribute("max_memory_MB", float(std::max(m.options.cache_mb, 1)));
  m.ts->attribute("gray_to_rgb", 1);
  // why: every file it opens is tiled and MIP-mapped (plain images are converted first);
  // anything else reaching it is a bug, not something to emulate slowly.
  m.ts->attribute("autotile", 0);
  m.ts->attribute("automip", 0);
  m.ts->attribute("max_open_files", 512);
}

TextureSystem::~TextureSystem() = default;

void TextureSystem::open_all(const std::vector<MaterialDesc>& materials) {
  ErrorList errors;
  auto one = [&](const std::optional<TextureDesc>& t) {
    if (!t || t->kind != TextureDesc::Kind::Image) return;
    try {
      open(*t);
    } catch (const Error& e) {
      for (const ErrorEntry& x : e.entries()) errors.add(x.file, x.location, x.message);
    }
  };
  for (const MaterialDesc& m : materials) {
    one(m.albedo.texture);
    one(m.roughness.texture);
    one(m.bump);
    one(m.subsurface.scale.texture);
    one(m.subsurface.coat_roughness.texture);
  }
  errors.throw_if_any();
}

std::shared_ptr<const Texture> TextureSystem::open(const TextureDesc& desc) { return impl_->open(desc); }

std::function<std::shared_ptr<const Texture>(const TextureDesc&)> TextureSystem::loader() {
  std::shared_ptr<Impl> impl = impl_;
  return [impl](const TextureDesc& d) { return impl->open(d); };
}

TextureStats TextureSystem::stats() const {
  const Impl& m = *impl_;
  TextureStats s;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    s = m.counts;
  }
  s.lookups = m.lookups.total();
  s.lookup_errors = m.lookup_errors.load(std::memory_order_relaxed);
  long long mem = 0, bytes = 0;
  m.ts->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64, &mem);
  m.ts->getattribute("stat:bytes_read", OIIO::TypeDesc::INT64, &bytes);
  s.cache_memory_bytes = mem;
  s.bytes_read = bytes;
  // why: OIIO keeps the peak tile memory but exposes it only in its report.
  s.cache_memory_peak_bytes = std::max<int64_t>(mem, peak_cache_memory(m.ts->getstats(1)));
  float mb = 0;
  m.ts->getattribute("max_memory_MB", mb);
  s.cache_mb = int(mb + 0.5f);
  s.layout_checks = m.layout_checks.tiles_read();
  return s;
}

uint64_t TextureSystem::lookups() const { return impl_->lookups.total(); }

TextureSystemOptions texture_system_options(const Shot& shot, const std::string& ocio_config) {
  TextureSystemOptions o;
  o.shot_file = shot.path;
  o.ocio_config = ocio_config;
  o.working_space = shot.color.working_space;
  o.cache_mb = shot.render.texture_cache_mb;
  return o;
}

std::string TextureSystem::oiio_report(int level) const { return impl_->ts->getstats(level); }

std::string TextureSystem::first_lookup_error() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->first_error;
}

const std::string& TextureSystem::cache_dir() const { return impl_->options.cache_dir; }

}  // namespace dermis
