#pragma once
/// Texture filters evaluated on texels read straight from OpenImageIO's tile cache
/// (private to src/io: included by texture_system.cpp only).
///
/// Through TextureSystem::texture every lookup paid for the general filter's set-up (about
/// 0.15 µs alone, more inside a render, at two lookups per camera sample); here a lookup is
/// a few texel reads from tiles that the calling thread keeps pinned in the same
/// ImageCache, so the cache's memory bound, its statistics and its file handling stay
/// OpenImageIO's.
///
/// Three kernels (documented in shading/material/texture.h and docs/scene-format.md):
/// - `bilinear`, TextureFilter::coarse (a probe hit's entry albedo and bumped normal, the
///   shading of later bounces): the level is the finest whose texels are at least as wide
///   as the footprint's larger axis (the coarser of the two levels around it: OpenImageIO's
///   MipModeOneLevel choice for a round footprint), one bilinear probe at texel centres
///   (x = s w - 1/2), the file's wrap per axis;
/// - `filtered`, TextureFilter::fine where the footprint is minified: anisotropic (below);
/// - `bicubic`, TextureFilter::fine where it is magnified.

#include <OpenImageIO/imagecache.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace dermis::texture_tiles {

enum class Wrap : uint8_t { black, clamp, periodic, mirror };
enum class Format : uint8_t { u8, u16, f16, f32 };

/// One MIP level: its size and its tiles' size, in texels.
struct Level {
  int width = 1, height = 1, tile_width = 1, tile_height = 1;
  int tile_shift_x = 0, tile_shift_y = 0;  ///< log2 of the tile's size (a power of two)
  float scale = 1;  ///< this level's texels per texel of the finest (the larger of the two axes' ratios)
};

/// A tiled MIP-mapped file as these lookups read it.
struct File {
  OIIO::ImageCache::ImageHandle* handle = nullptr;
  uint32_t id = 0;  ///< unique within its system: the tile memo's key
  int channels = 0;
  Format format = Format::f32;
  std::vector<Level> levels;
};

/// Whether the cache keeps a file's tiles as the file lays them out, found by reading one
/// tile, remembered per layout (channels, texel type, tile size) for one cache: the answer
/// depends on the cache's settings and that layout, not on the file, and a UDIM set of a
/// thousand tiles would otherwise read a thousand tiles when it is opened. Thread-safe.
class LayoutChecks {
 public:
  /// The remembered answer for `key`, or -1.
  int find(uint64_t key) const;
  void remember(uint64_t key, bool same);
  /// Tiles read to check a layout so far.
  int tiles_read() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<uint64_t, bool>> known_;
  int reads_ = 0;
};

/// Describes `path` (already opened by the system) into `out`. False when its layout is
/// not one these lookups read (more than 4 channels, an unusual texel type, untiled, tiles
/// whose size is not a power of two, or held by the cache in another layout: `checks`):
/// the caller then keeps OpenImageIO's own filter for it, and `why` says what it found.
bool describe(OIIO::ImageCache& ic, const std::string& path, uint32_t id, LayoutChecks& checks, File& out,
              std::string& why);

/// The tiles one thread keeps pinned (ImageCache::get_tile) for its lookups: a
/// direct-mapped table, a tile released when another takes its slot, all of them when the
/// pinned bytes would pass the memo's budget and when the memo is destroyed (which its
/// system does before destroying the cache). Used by one
/// thread at a time: a system keys its memos by thread id, and a thread that starts later
/// with a dead one's id takes over its memo after `adopt` (the pinned tiles belong to the
/// cache, not to a thread; OpenImageIO's per-thread record does, and dies with its thread).
class Memo {
 public:
  /// `budget_bytes`: the most texel bytes the memo keeps pinned, beyond the tiles of the
  /// current begin() set (at most 16).
  Memo(OIIO::ImageCache* ic, size_t budget_bytes);
  /// Makes the calling thread the memo's user (its ImageCache::Perthread for the reads).
  void adopt() { pt_ = ic_->get_perthread_info(); }
  ~Memo();
  Memo(const Memo&) = delete;
  Memo& operator=(const Memo&) = delete;

  /// The texels of the tile holding texel (x, y) of `level` and that tile's origin; null
  /// (and `error` set) when the cache cannot read it. The texels stay valid until the next
  /// begin(): a tile returned since then is never released, even when another takes its
  /// slot or the budget empties the memo (it is released at the next begin()).
  const void* tile(const File& f, int level, int x, int y, int& x0, int& y0, std::string& error);
  /// Starts a set of tile() calls whose texels are read together (the texels of one
  /// gather, which may lie in up to 16 tiles); the tiles of the previous set may go.
  void begin();
  /// Texel bytes pinned now.
  size_t pinned_bytes() const { return pinned_; }

 private:
  // why 128: a miss costs OpenImageIO's own tile lookup (a hash, a reference count) and
  // probe hits land anywhere on an asset's tiles; on the painted head (albedo and bump,
  // 3.5 MiB of 64 x 64 half tiles) 32 slots left albedo + bump at 1.188x a constant
  // render, 128 at 1.161x, 256 no better (bench_texture). The budget, not the slots,
  // bounds the memory.
  static constexpr int kSlotBits = 7;
  static constexpr int kSlots = 1 << kSlotBits;
  struct Slot {
    uint64_t key = ~uint64_t(0);
    OIIO::ImageCache::Tile* tile = nullptr;
    const void* texels = nullptr;
    int x0 = 0, y0 = 0;
    size_t bytes = 0;
    uint32_t set = 0;  ///< the begin() set that last returned it
  };
  void release(Slot& s);
  /// Frees the slot: its tile is released now, or at the next begin() when the current set
  /// returned it (its texels may still be read).
  void retire(Slot& s);
  OIIO::ImageCache* ic_;
  OIIO::ImageCache::Perthread* pt_;
  size_t budget_;
  size_t pinned_ = 0;
  uint32_t set_ = 1;
  Slot slots_[kSlots];
  struct Held {
    OIIO::ImageCache::Tile* tile;
    size_t bytes;
  };
  Held held_[16];  ///< tiles of the current set whose slots went to others
  int held_count_ = 0;
};

/// One file of a joint lookup and where its results go: `n` channels into `out`, and the
/// first channel's derivatives in s and t into `dds`/`ddt` when they are given.
struct Query {
  const File* file = nullptr;
  int n = 1;
  float* out = nullptr;
  float* dds = nullptr;
  float* ddt = nullptr;
};

/// The most files one joint lookup reads.
inline constexpr int kMaxJoint = 4;

/// True when two files have the same levels (sizes, tile sizes): a joint lookup computes
/// the level, the texel positions and the filter weights once for all its files, which
/// then hold for each of them exactly as if it were looked up alone.
bool same_levels(const File& a, const File& b);

/// The joint forms of the three kernels below: the files of `q` (1 to kMaxJoint, all with
/// same_levels as q[0]) looked up at the same coordinates and footprint, each with the
/// results it would have alone (bit for bit). False (and `error` set) when a tile cannot be
/// read; every query's results are then 0.
bool bilinear(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, std::string& error);
bool filtered(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, std::string& error);
bool bicubic(const Query* q, int nq, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, std::string& error);

/// One bilinear probe of `f` at (s, t) (OpenImageIO's texture coordinates: t down) with
/// the footprint's axes (dsdx, dtdx) and (dsdy, dtdy): `n` channels into `out` (a
/// one-channel file replicated, channels the file lacks 0), and when `dds`/`ddt` are
/// given the first channel's derivatives in s and t. False (and `error` set) when a tile
/// cannot be read; `out` is then 0.
bool bilinear(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, int n, float* out, float* dds, float* ddt, std::string& error);

/// The largest ratio of a footprint's length to its width that `filtered` follows: a
/// longer one is widened to it (blurred across, as OpenImageIO does beyond its
/// `anisotropic` option).
inline constexpr float kMaxAnisotropy = 16;

/// The fine filter of a minified lookup, with the same arguments and results as
/// `bilinear`: probes spaced a texel apart (at most kMaxAnisotropy) along the footprint's
/// major axis, each the bilinear blend of the two MIP levels around the footprint's width
/// across that axis (its area over the major axis' length, at least 1/kMaxAnisotropy of
/// it), weighed equally. A footprint under a texel in both directions is one bilinear
/// probe of the finest level.
bool filtered(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, int n, float* out, float* dds, float* ddt, std::string& error);

/// A magnified lookup (a footprint under a quarter texel): the uniform cubic B-spline of
/// the finest level's 4 x 4 texels around (s, t) (OpenImageIO's bicubic interpolation),
/// and the first channel's derivatives. Arguments and results as `bilinear`'s.
bool bicubic(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, int n, float* out, float* dds,
             float* ddt, std::string& error);

}  // namespace dermis::texture_tiles
