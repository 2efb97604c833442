#pragma once
/// Coarse texture lookups read straight from OpenImageIO's tile cache (private to
/// src/io: included by texture_system.cpp only).
///
/// A TextureFilter::coarse lookup (a probe hit's entry albedo and bumped normal, the
/// shading of later bounces) is one bilinear probe within one MIP level. Through
/// TextureSystem::texture each such lookup paid for the general filter's set-up (about
/// 0.15 µs alone, more inside a render); here it is a few texel reads from tiles that
/// the calling thread keeps pinned in the same ImageCache, so the cache's memory bound,
/// its statistics and its file handling are OpenImageIO's as before.
///
/// The kernel, documented in shading/material/texture.h: the level is the finest whose
/// texels are at least as wide as the footprint's larger axis (the coarser of the two
/// levels around it: OpenImageIO's MipModeOneLevel choice for a round footprint), one
/// bilinear probe at texel centres (x = s w - 1/2), the file's wrap per axis.

#include <OpenImageIO/imagecache.h>

#include <cstdint>
#include <string>
#include <vector>

namespace dermis::texture_tiles {

enum class Wrap : uint8_t { black, clamp, periodic, mirror };
enum class Format : uint8_t { u8, u16, f16, f32 };

/// One MIP level: its size and its tiles' size, in texels.
struct Level {
  int width = 1, height = 1, tile_width = 1, tile_height = 1;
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

/// Describes `path` (already opened by the system) into `out`. False when its layout is
/// not one these lookups read (more than 4 channels, an unusual texel type, untiled):
/// the caller then keeps OpenImageIO's own filter for it.
bool describe(OIIO::ImageCache& ic, const std::string& path, uint32_t id, File& out);

/// The tiles one thread keeps pinned (ImageCache::get_tile) for its coarse lookups: a
/// small direct-mapped table, a tile released when another takes its slot and all of
/// them when the memo is destroyed (which its system does before destroying the cache).
/// Never shared between threads.
class Memo {
 public:
  explicit Memo(OIIO::ImageCache* ic);
  ~Memo();
  Memo(const Memo&) = delete;
  Memo& operator=(const Memo&) = delete;

  /// The texels of the tile holding texel (x, y) of `level` and that tile's origin; null
  /// (and `error` set) when the cache cannot read it.
  const void* tile(const File& f, int level, int x, int y, int& x0, int& y0, std::string& error);

 private:
  static constexpr int kSlots = 16;
  struct Slot {
    uint64_t key = ~uint64_t(0);
    OIIO::ImageCache::Tile* tile = nullptr;
    const void* texels = nullptr;
    int x0 = 0, y0 = 0;
  };
  OIIO::ImageCache* ic_;
  OIIO::ImageCache::Perthread* pt_;
  Slot slots_[kSlots];
};

/// One bilinear probe of `f` at (s, t) (OpenImageIO's texture coordinates: t down) with
/// the footprint's axes (dsdx, dtdx) and (dsdy, dtdy): `n` channels into `out` (a
/// one-channel file replicated, channels the file lacks 0), and when `dds`/`ddt` are
/// given the first channel's derivatives in s and t. False (and `error` set) when a tile
/// cannot be read; `out` is then 0.
bool bilinear(const File& f, Memo& memo, Wrap swrap, Wrap twrap, float s, float t, float dsdx, float dtdx,
              float dsdy, float dtdy, int n, float* out, float* dds, float* ddt, std::string& error);

}  // namespace dermis::texture_tiles
