#include "src/io/frame_check.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <exception>

namespace dermis {

namespace {

std::string join(std::vector<std::string> names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

}  // namespace

std::string exr_frame_problem(const std::string& path, int width, int height,
                              const std::vector<std::string>& channels) {
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "cannot be read: " + OIIO::geterror();
    if (std::string(in->format_name()) != "openexr") return "is not an OpenEXR file";
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width != width || spec.height != height)
      return "is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ", expected " +
             std::to_string(width) + "x" + std::to_string(height);
    std::vector<std::string> have(spec.channelnames.begin(), spec.channelnames.end()), want = channels;
    std::sort(have.begin(), have.end());
    std::sort(want.begin(), want.end());
    if (have != want) return "has channels " + join(have) + ", expected " + join(want);
    // why: a truncated file has a valid header; only reading every scanline finds it.
    std::vector<float> buf(size_t(width) * size_t(height) * spec.channelnames.size());
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data()))
      return "is truncated or corrupt: " + in->geterror();
    in->close();
    return "";
  } catch (const std::exception& e) {
    return std::string("cannot be read: ") + e.what();
  }
}

}  // namespace dermis
