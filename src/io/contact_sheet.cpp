#include "src/io/contact_sheet.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "src/core/error.h"
#include "src/io/color.h"
#include "src/io/oiio_write.h"

namespace dermis {

namespace {

namespace IBA = OIIO::ImageBufAlgo;

// Debian's fonts-dejavu-core; OpenImageIO searches its own font folders when it is absent.
constexpr const char* kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

bool ends_with_nocase(const std::string& s, const char* suffix) {
  std::string t(suffix);
  if (s.size() < t.size()) return false;
  for (size_t i = 0; i < t.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - t.size() + i])) != t[i]) return false;
  return true;
}

/// The display image of one frame as float RGB, or nothing when it cannot be read.
std::optional<OIIO::ImageBuf> load_display(const std::string& path, const DisplayTransform* display) {
  if (ends_with_nocase(path, ".exr")) {
    if (!display) return std::nullopt;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return std::nullopt;
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return std::nullopt;
    auto channel = [&](const char* n) {
      for (int c = 0; c < spec.nchannels; ++c)
        if (spec.channelnames[c] == n) return c;
      return -1;
    };
    int r = channel("R"), g = channel("G"), b = channel("B");
    if (r < 0 || g < 0 || b < 0) return std::nullopt;
    // why: opaque, as the previews are: the environment shows as it lights the shot.
    Image img(spec.width, spec.height, {"R", "G", "B"});
    for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) {
      const float* s = px.data() + i * spec.nchannels;
      float* d = img.pixels.data() + i * 3;
      d[0] = s[r], d[1] = s[g], d[2] = s[b];
    }
    std::vector<uint8_t> bytes = display->to_display(img);
    OIIO::ImageBuf buf(OIIO::ImageSpec(spec.width, spec.height, 4, OIIO::TypeDesc::UINT8));
    buf.set_pixels(buf.roi(), OIIO::TypeDesc::UINT8, bytes.data());
    return IBA::channels(buf, 3, {0, 1, 2});
  }
  OIIO::ImageBuf buf(path);
  if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT) || buf.nchannels() < 1) return std::nullopt;
  if (buf.nchannels() >= 3) return IBA::channels(buf, 3, {0, 1, 2});
  return IBA::channels(buf, 3, {0, 0, 0});
}

}  // namespace

SheetResult write_contact_sheet(const std::string& path, const std::vector<SheetFrame>& frames,
                                const SheetOptions& options, const DisplayTransform* exr_display) {
  SheetResult result;
  std::vector<std::optional<OIIO::ImageBuf>> images;
  int fw = 0, fh = 0;
  for (const SheetFrame& f : frames) {
    images.push_back(f.path.empty() ? std::nullopt : load_display(f.path, exr_display));
    if (!f.path.empty() && !images.back()) result.unreadable.push_back(f.frame);
    if (images.back() && fw == 0) fw = images.back()->spec().width, fh = images.back()->spec().height;
  }
  if (fw == 0) throw RenderFailure("cannot write contact sheet " + path + ": none of the frames can be read");

  // Layout: tiles of the first frame's aspect, labels under each, a title line on top.
  const int n = int(frames.size());
  const int tw = options.tile_width > 0 ? options.tile_width : std::clamp(fw, 32, 320);
  const int th = std::max(1, int(std::lround(double(tw) * fh / fw)));
  int cols = options.columns;
  if (cols <= 0) cols = std::clamp(int(std::ceil(std::sqrt(double(n) * th / tw))), 1, n);
  cols = std::min(cols, n);
  const int rows = (n + cols - 1) / cols;
  const int gap = 6, font = std::clamp(tw / 14, 10, 20), label = font + 8;
  const int title = options.title.empty() ? 0 : font + 14;
  const int W = gap + cols * (tw + gap), H = title + gap + rows * (th + label + gap);

  OIIO::ImageBuf sheet(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT));
  IBA::fill(sheet, {0.12f, 0.12f, 0.12f});
  const std::string fontname = std::filesystem::exists(kFont) ? kFont : "";
  bool text_ok = true;
  auto text = [&](int x, int y, const std::string& s, float grey) {
    if (text_ok) text_ok = IBA::render_text(sheet, x, y, s, font, fontname, {grey, grey, grey});
  };
  if (title) text(gap, gap + font, options.title, 0.95f);
  for (int i = 0; i < n; ++i) {
    const int x0 = gap + (i % cols) * (tw + gap), y0 = title + gap + (i / cols) * (th + label + gap);
    OIIO::ROI cell(x0, x0 + tw, y0, y0 + th, 0, 1, 0, 3);
    std::string caption = "frame " + std::to_string(frames[size_t(i)].frame);
    if (images[size_t(i)]) {
      OIIO::ImageBuf thumb = IBA::resize(*images[size_t(i)], "", 0, OIIO::ROI(0, tw, 0, th, 0, 1, 0, 3));
      IBA::paste(sheet, x0, y0, 0, 0, thumb);
    } else {
      IBA::fill(sheet, {0.35f, 0.06f, 0.06f}, cell);
      caption += frames[size_t(i)].path.empty() ? " (missing)" : " (unreadable)";
    }
    text(x0 + 2, y0 + th + font + 2, caption, 0.85f);
  }
  if (!text_ok) result.warning = "no font for the labels (install fonts-dejavu-core): " + sheet.geterror();

  std::vector<uint8_t> bytes(size_t(W) * H * 3);
  sheet.get_pixels(sheet.roi(), OIIO::TypeDesc::UINT8, bytes.data());
  OIIO::ImageSpec spec(W, H, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("Software", "Dermis contact sheet");
  write_oiio_atomically(path, "png", "contact sheet", spec, OIIO::TypeDesc::UINT8, bytes.data());
  result.tiles = n;
  return result;
}

}  // namespace dermis
