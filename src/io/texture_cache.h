#pragma once
/// The on-disk cache of converted textures (internal to src/io/texture_system.cpp):
/// content fingerprints for the cache keys and the conversion of one image file into a
/// tiled MIP-mapped texture with ImageBufAlgo::make_texture.

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dermis::texture_cache {

/// A 128-bit fingerprint (farmhash Fingerprint128, stable across runs and machines) of the
/// bytes of `path`, as 32 hex digits, read in 4 MiB chunks. nullopt with `error` set when
/// the file cannot be read.
std::optional<std::string> fingerprint_file(const std::string& path, std::string& error);

/// The same fingerprint of a string (cache keys made of several parts).
std::string fingerprint_text(const std::string& text);

/// What an image file is, from its header: enough to choose its default colour space and
/// whether it can be sampled as it is.
struct FileInfo {
  int width = 0, height = 0;
  int channels = 0;              ///< in the file
  bool is_float = false;         ///< half, float or double texels (else integer)
  int bits = 8;                  ///< bits per channel
  bool tiled_mipmapped = false;  ///< tiled with a MIP chain (or a single texel): a texture already
};

/// Reads the header of the first subimage. nullopt with `error` set (OIIO's message) for a
/// missing, unreadable, deep or empty image.
std::optional<FileInfo> inspect(const std::string& path, std::string& error);

struct Conversion {
  std::string source;  ///< the image file
  std::string output;  ///< the cache file to create (written to a temporary, then renamed)
  /// Channels kept: 3 (R, G, B: the first three) or 1 (Y: the first); alpha and any other
  /// channel are dropped (materials have no use for them).
  int channels = 3;
  /// Store the converted texels as half floats (a colour conversion of integer texels
  /// would band if stored back in 8 bits); else the source's own format.
  bool store_half = false;
  /// Converts `n` packed RGB float texels in place; empty = no colour conversion. A
  /// one-channel image is converted as grey (v, v, v) and keeps the mean of the result.
  std::function<void(float* rgb, long n)> convert_rgb;
  std::vector<std::pair<std::string, std::string>> metadata;  ///< written into the file
};

/// Converts as described. Returns false with `error` set when the source's texels cannot
/// be read (bad input); throws dermis::RenderFailure naming the output when writing fails.
bool convert(const Conversion& c, std::string& error);

}  // namespace dermis::texture_cache
