#include "src/io/image_input.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>

#include "src/core/error.h"

namespace dermis {

namespace {

int find_channel(const OIIO::ImageSpec& spec, const char* name) {
  for (int c = 0; c < spec.nchannels; ++c)
    if (spec.channelnames[c] == name) return c;
  return -1;
}

/// The first subimage's pixels as float, all channels interleaved.
std::vector<float> read_all(const std::string& path, OIIO::ImageSpec& spec) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path, "", "no such image file");

  auto in = OIIO::ImageInput::open(path);
  if (!in) throw Error(path, "", "cannot read image: " + OIIO::geterror());
  spec = in->spec();
  if (spec.deep) throw Error(path, "", "cannot read image: deep images are not supported");
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    throw Error(path, "", "cannot read image: empty or volumetric image");
  std::vector<float> buf(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data()))
    throw Error(path, "", "cannot read image: " + in->geterror());
  in->close();
  return buf;
}

}  // namespace

Image read_image_channels(const std::string& path) {
  OIIO::ImageSpec spec;
  std::vector<float> buf = read_all(path, spec);
  Image img(spec.width, spec.height, std::vector<std::string>(spec.channelnames.begin(), spec.channelnames.end()));
  img.pixels = std::move(buf);
  return img;
}

Image read_image(const std::string& path) {
  OIIO::ImageSpec spec;
  std::vector<float> buf = read_all(path, spec);
  const int nch = spec.nchannels;

  // Which file channels become R, G, B, A: by name, else by position (grey for 1-2 channels).
  int src[3] = {find_channel(spec, "R"), find_channel(spec, "G"), find_channel(spec, "B")};
  if (src[0] < 0 || src[1] < 0 || src[2] < 0) {
    if (nch >= 3)
      src[0] = 0, src[1] = 1, src[2] = 2;
    else
      src[0] = src[1] = src[2] = 0;
  }
  int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : find_channel(spec, "A");
  if (alpha < 0 && nch == 2) alpha = 1;  // why: a two-channel file is luminance + alpha

  Image img(spec.width, spec.height,
            alpha >= 0 ? std::vector<std::string>{"R", "G", "B", "A"} : std::vector<std::string>{"R", "G", "B"});
  const size_t npix = size_t(spec.width) * spec.height;
  const int out_nch = img.nchannels();
  for (size_t i = 0; i < npix; ++i) {
    const float* s = buf.data() + i * nch;
    float* d = img.pixels.data() + i * out_nch;
    for (int c = 0; c < 3; ++c) d[c] = s[src[c]];
    if (alpha >= 0) d[3] = s[alpha];
  }
  return img;
}

}  // namespace dermis
