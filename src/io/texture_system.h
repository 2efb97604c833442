#pragma once
/// Image textures through OpenImageIO's TextureSystem: the implementation of shading's
/// Texture interface that the application injects when it builds the shot's materials.
///
/// Every texture the renderer samples is a tiled, MIP-mapped file in the working colour
/// space (or raw data):
/// - a tiled MIP-mapped file (a `.tx` made by `maketx`, a tiled MIP-mapped TIFF or EXR)
///   whose colour space needs no conversion is used directly;
/// - anything else (PNG, JPEG, scanline EXR/TIFF, or a `.tx` in another colour space) is
///   converted ONCE into a content-addressed cache: its texels are converted to the working
///   space through the shot's OpenColorIO config, then ImageBufAlgo::make_texture writes a
///   tiled MIP-mapped file named by a hash of the file's bytes and of the conversion. A
///   second render (any process sharing the folder) finds it and converts nothing; files
///   are written under a temporary name and renamed, so concurrent processes never see a
///   partial texture.
/// Colour conversion therefore happens per texel at conversion time, never per lookup.
///
/// UDIM sets (`name.<UDIM>.ext`, tiles 1001 + u + 10 v in the Mari convention, v up) are
/// resolved per lookup from the (u, v) coordinate by a tile table built when the texture
/// is opened; each tile is its own file (converted or direct) and is filtered within its
/// tile. Lookups use the shading point's UV footprint (OBJ uv with v up; OIIO's t = 1 - v)
/// for MIP selection. TextureFilter::fine is OIIO's bicubic interpolation where the
/// footprint is narrower than a quarter texel of the tile's finest level, and elsewhere an
/// anisotropic MIP filter; TextureFilter::coarse is one bilinear probe within one MIP level.
/// All three read the texels from the system's own tile cache (src/io/texture_tiles.h: a
/// TextureSystem::texture call costs several times as much); TextureSystem::texture itself
/// serves only files whose layout those cannot read.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "shading/material/texture.h"
#include "src/scene/shot.h"

namespace dermis {

/// The texture cache folder when none is given: $DERMIS_TEXTURE_CACHE if set and not
/// empty, else $XDG_CACHE_HOME/dermis/textures, else $HOME/.cache/dermis/textures, else
/// <system temp>/dermis-textures.
std::string default_texture_cache_dir();

struct TextureSystemOptions {
  std::string shot_file;    ///< named in error messages (with each texture's JSON pointer)
  std::string ocio_config;  ///< resolved OCIO config path (DisplayTransform::config_path())
  std::string working_space = "lin_rec709";
  std::string cache_dir;  ///< converted textures; empty = default_texture_cache_dir()
  int cache_mb = 1024;    ///< bound of the in-memory tile cache (OIIO max_memory_MB)
};

/// The options for a shot: its OCIO config (as resolved by DisplayTransform), working
/// space, cache bound (render.texture_cache_mb) and the default cache folder.
TextureSystemOptions texture_system_options(const Shot& shot, const std::string& ocio_config);

/// Counters of one TextureSystem (this process only).
struct TextureStats {
  uint64_t lookups = 0;                 ///< Texture::rgb / scalar calls (filtered lookups)
  int files = 0;                        ///< image files (UDIM tiles counted one by one) opened
  int converted = 0;                    ///< files converted into the cache by this process
  int cache_hits = 0;                   ///< files whose conversion was already in the cache
  int direct = 0;                       ///< tiled MIP-mapped files used as they are
  double convert_seconds = 0;           ///< wall time spent converting (reading, OCIO, make_texture)
  double hash_seconds = 0;              ///< wall time spent hashing file contents for the cache keys
  int64_t cache_memory_bytes = 0;       ///< tile cache memory in use now (OIIO stat:cache_memory_used)
  int64_t cache_memory_peak_bytes = 0;  ///< peak tile cache memory (OIIO's report)
  int64_t bytes_read = 0;               ///< texel bytes read from disk (OIIO stat:bytes_read)
  int cache_mb = 0;                     ///< the bound in force
  int layout_checks = 0;                ///< tiles read at open to check the cache's layout (one per layout)
  uint64_t lookup_errors = 0;           ///< lookups OIIO failed (the texture reads black there)
  /// Files filtered by TextureSystem::texture because Dermis cannot read their tiles
  /// directly (slower lookups; docs/scene-format.md, Lookups), and for the first 8 of them
  /// "file: why".
  int oiio_filtered = 0;
  std::vector<std::string> oiio_filtered_notes;
};

/// Opens image textures for the materials of a shot. Thread-safe for lookups; `open` and
/// `open_all` are meant for the single-threaded set-up before rendering. The textures it
/// returns keep the system alive.
class TextureSystem {
 public:
  /// Throws dermis::Error when the OCIO config cannot be read or the working space is not
  /// in it (DisplayTransform has normally checked both already).
  explicit TextureSystem(TextureSystemOptions options);
  ~TextureSystem();
  TextureSystem(const TextureSystem&) = delete;
  TextureSystem& operator=(const TextureSystem&) = delete;

  /// Opens (converting where needed) every image texture of `materials`, so that each
  /// problem is found before anything renders: all of them are reported in one
  /// dermis::Error, each naming the shot file and the texture's JSON pointer (`/texture`
  /// for an unreadable file or tile, `/colorspace` for an unknown colour space). Throws
  /// dermis::RenderFailure when the cache folder cannot be written.
  void open_all(const std::vector<MaterialDesc>& materials);

  /// The texture of `desc` (an image texture): opened once per (path, colour space,
  /// wrap, use); later calls return the same object. Throws as open_all does.
  std::shared_ptr<const Texture> open(const TextureDesc& desc);

  /// `open` as a TextureLoader (src/render/materials.h) for make_materials.
  std::function<std::shared_ptr<const Texture>(const TextureDesc&)> loader();

  TextureStats stats() const;
  /// Lookups so far (cheap: stats() also queries OIIO).
  uint64_t lookups() const;
  /// OpenImageIO's own statistics report (level 1 to 5), for --verbose runs and benches.
  std::string oiio_report(int level = 1) const;
  /// The first lookup error OIIO reported, or empty. A render with lookup errors failed.
  std::string first_lookup_error() const;
  const std::string& cache_dir() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace dermis
