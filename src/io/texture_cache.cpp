#include "src/io/texture_cache.h"

#include <OpenImageIO/hash.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "src/core/error.h"
#include "src/io/atomic_file.h"

namespace dermis::texture_cache {

namespace {

std::string hex128(OIIO::farmhash::uint128_t h) {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)OIIO::farmhash::Uint128High64(h),
                (unsigned long long)OIIO::farmhash::Uint128Low64(h));
  return buf;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::optional<std::string> fingerprint_file(const std::string& path, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open the file";
    return std::nullopt;
  }
  // why: chunked, so that memory stays bounded for any file size; the chunk digests and
  // the length are then fingerprinted together (a change anywhere changes the result).
  constexpr size_t kChunk = size_t(4) << 20;
  std::vector<char> buf(kChunk);
  std::vector<uint64_t> digests;
  uint64_t total = 0;
  while (in) {
    in.read(buf.data(), std::streamsize(kChunk));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    total += uint64_t(got);
    OIIO::farmhash::uint128_t h = OIIO::farmhash::Fingerprint128(buf.data(), size_t(got));
    digests.push_back(OIIO::farmhash::Uint128Low64(h));
    digests.push_back(OIIO::farmhash::Uint128High64(h));
  }
  if (in.bad()) {
    error = "read error";
    return std::nullopt;
  }
  digests.push_back(total);
  return hex128(
      OIIO::farmhash::Fingerprint128(reinterpret_cast<const char*>(digests.data()), digests.size() * sizeof(uint64_t)));
}

std::string fingerprint_text(const std::string& text) {
  return hex128(OIIO::farmhash::Fingerprint128(text.data(), text.size()));
}

std::optional<FileInfo> inspect(const std::string& path, std::string& error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    error = trim(OIIO::geterror());
    if (error.empty()) error = "not an image OpenImageIO can read";
    return std::nullopt;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) {
    error = "a deep image cannot be a texture";
    return std::nullopt;
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    error = "the image is empty";
    return std::nullopt;
  }
  FileInfo info;
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  info.is_float = spec.format.is_floating_point();
  info.bits = int(spec.format.size()) * 8;
  const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
  // A texture already: tiled, with a second MIP level (or nothing to MIP-map).
  const bool single_texel = spec.width == 1 && spec.height == 1;
  info.tiled_mipmapped = tiled && (single_texel || in->seek_subimage(0, 1));
  in->close();
  return info;
}

bool convert(const Conversion& c, std::string& error) {
  // Texels as stored, colour unassociated from alpha (PNG's definition; OIIO would
  // otherwise premultiply on read and darken the colour where alpha < 1).
  OIIO::ImageSpec read_config;
  read_config.attribute("oiio:UnassociatedAlpha", 1);
  OIIO::ImageBuf src(c.source, 0, 0, nullptr, &read_config);
  if (!src.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
    error = trim(src.geterror());
    return false;
  }
  const OIIO::ImageSpec& in = src.spec();
  const int nch = c.channels;
  const long npix = long(in.width) * in.height;
  std::vector<float> texels(size_t(npix) * nch);
  OIIO::ROI roi(in.x, in.x + in.width, in.y, in.y + in.height, 0, 1, 0, nch);
  if (!src.get_pixels(roi, OIIO::TypeDesc::FLOAT, texels.data())) {
    error = trim(src.geterror());
    return false;
  }
  // Colour conversion, once per texel.
  if (c.convert_rgb) {
    if (nch == 3) {
      c.convert_rgb(texels.data(), npix);
    } else {
      std::vector<float> rgb(size_t(npix) * 3);
      for (long i = 0; i < npix; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = texels[i];
      c.convert_rgb(rgb.data(), npix);
      for (long i = 0; i < npix; ++i) texels[i] = (rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) * (1.0f / 3.0f);
    }
  }
  OIIO::ImageSpec spec(in.width, in.height, nch, OIIO::TypeDesc::FLOAT);
  spec.x = in.x;
  spec.y = in.y;
  spec.full_x = in.full_x;
  spec.full_y = in.full_y;
  spec.full_width = in.full_width;
  spec.full_height = in.full_height;
  spec.channelnames = nch == 3 ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"};
  OIIO::ImageBuf buf(spec, texels.data());

  OIIO::ImageSpec config;
  // why: a converted integer texture is stored as half (8 bits would band in linear);
  // otherwise the source's own storage type (an 8-bit raw texture stays 8-bit).
  config.format = c.store_half ? OIIO::TypeDesc(OIIO::TypeDesc::HALF) : src.nativespec().format;
  config.tile_width = 64;
  config.tile_height = 64;
  config.tile_depth = 1;
  config.attribute("compression", "zip");
  config.attribute("maketx:fileformatname", "tiff");
  // why: OIIO's TIFF writer promotes half to float unless asked to keep it.
  config.attribute("tiff:half", 1);
  // why: the cache key already identifies the content; OIIO's SHA-1 pass would read it twice.
  config.attribute("maketx:hash", 0);
  config.attribute("maketx:fixnan", "box3");  // a NaN texel must not spread through the MIP levels
  for (const auto& [k, v] : c.metadata) config.attribute(k, v);

  AtomicFile out(c.output);
  std::ostringstream log;
  if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, out.temp_path(), config, &log)) {
    std::string msg = trim(OIIO::geterror());
    if (msg.empty()) msg = trim(log.str());
    throw RenderFailure("cannot write the converted texture " + c.output + " (from " + c.source + "): " + msg);
  }
  out.commit();
  return true;
}

}  // namespace dermis::texture_cache
