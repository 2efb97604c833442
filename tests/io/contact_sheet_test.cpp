// Contact sheets: the grid's size follows the frames and columns, each cell holds its
// frame's image, missing frames are marked, labels are drawn.
#include "src/io/contact_sheet.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "src/core/error.h"
#include "tests/io/io_test_util.h"

namespace dermis {
namespace {

using test::TempDir;

/// A flat-coloured PNG of w x h.
void flat_png(const std::string& path, int w, int h, float r, float g, float b) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8));
  OIIO::ImageBufAlgo::fill(buf, {r, g, b});
  ASSERT_TRUE(buf.write(path));
}

std::array<float, 3> pixel(const OIIO::ImageBuf& b, int x, int y) {
  float p[3];
  b.getpixel(x, y, p, 3);
  return {p[0], p[1], p[2]};
}

TEST(ContactSheet, GridOfFramesWithMissingOnesMarked) {
  TempDir dir;
  flat_png(dir / "f.1.png", 40, 20, 0, 0, 1);
  flat_png(dir / "f.2.png", 40, 20, 0, 1, 0);
  flat_png(dir / "f.4.png", 40, 20, 1, 1, 1);
  SheetOptions o;
  o.columns = 2;
  o.title = "test";
  SheetResult r = write_contact_sheet(
      dir / "sheet.png", {{1, dir / "f.1.png"}, {2, dir / "f.2.png"}, {3, ""}, {4, dir / "f.4.png"}}, o, nullptr);
  EXPECT_EQ(r.tiles, 4);
  EXPECT_TRUE(r.unreadable.empty());
  EXPECT_TRUE(r.warning.empty()) << r.warning;  // the DejaVu font is installed
  OIIO::ImageBuf sheet(dir / "sheet.png");
  ASSERT_TRUE(sheet.read());
  const int W = sheet.spec().width, H = sheet.spec().height;
  EXPECT_EQ(W, 6 + 2 * (40 + 6));  // two columns of 40 px tiles
  EXPECT_GT(H, 2 * 20);
  bool blue = false, green = false, red = false, white = false, text = false;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      auto p = pixel(sheet, x, y);
      blue = blue || (p[2] > 0.9f && p[0] < 0.1f && p[1] < 0.1f);
      green = green || (p[1] > 0.9f && p[0] < 0.1f && p[2] < 0.1f);
      red = red || (p[0] > 0.3f && p[0] < 0.4f && p[1] < 0.1f);
      white = white || (p[0] > 0.99f && p[1] > 0.99f && p[2] > 0.99f);
      // Label text: light grey pixels outside the tiles (the background is 0.12).
      text = text || (std::abs(p[0] - p[1]) < 0.02f && p[0] > 0.5f && p[0] < 0.9f);
    }
  EXPECT_TRUE(blue && green && red && white);
  EXPECT_TRUE(text);
  // Cells in reading order below the title line (font 10 px for 40 px tiles: a 24 px
  // title, 18 px labels, 6 px gaps): blue, green / missing, white.
  const int x0 = 6 + 20, x1 = 6 + 46 + 20, y0 = 24 + 6 + 10, y1 = 24 + 6 + (20 + 18 + 6) + 10;
  EXPECT_GT(pixel(sheet, x0, y0)[2], 0.9f);
  EXPECT_GT(pixel(sheet, x1, y0)[1], 0.9f);
  EXPECT_NEAR(pixel(sheet, x0, y1)[0], 0.35f, 0.01f);
  EXPECT_GT(pixel(sheet, x1, y1)[0], 0.99f);
}

TEST(ContactSheet, UnreadableFramesAreReportedAndNoFrameAtAllIsAFailure) {
  TempDir dir;
  flat_png(dir / "a.png", 16, 16, 1, 0, 0);
  { std::ofstream(dir / "b.png") << "not a png"; }
  SheetResult r = write_contact_sheet(dir / "s.png", {{1, dir / "a.png"}, {2, dir / "b.png"}}, {}, nullptr);
  EXPECT_EQ(r.unreadable, std::vector<int>{2});
  EXPECT_THROW(write_contact_sheet(dir / "t.png", {{1, ""}, {2, dir / "b.png"}}, {}, nullptr), RenderFailure);
  EXPECT_FALSE(std::filesystem::exists(dir / "t.png"));
}

}  // namespace
}  // namespace dermis
