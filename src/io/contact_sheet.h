#pragma once
/// A contact sheet: one PNG with a grid of a sequence's display images, each labelled
/// with its frame number (through OpenImageIO, text in DejaVu Sans from Debian's
/// fonts-dejavu-core), for reviewing an animated render at a glance.

#include <string>
#include <vector>

namespace dermis {

class DisplayTransform;

/// One cell of the grid: a PNG display image, or an EXR shown through the sheet's
/// display transform; an empty path is a missing frame (drawn as a dark red cell).
struct SheetFrame {
  int frame = 0;
  std::string path;
};

struct SheetOptions {
  int columns = 0;     ///< 0: about as many rows as columns in pixels
  int tile_width = 0;  ///< thumbnail width; 0: the frames' width, at most 320
  std::string title;   ///< a line above the grid (empty: none)
};

struct SheetResult {
  int tiles = 0;
  std::vector<int> unreadable;  ///< frames whose file could not be read (drawn like missing ones)
  std::string warning;          ///< e.g. no font found: the sheet has no labels
};

/// Writes the sheet to `path` (PNG, written under a temporary name and renamed). EXR
/// cells need `exr_display`. Throws dermis::RenderFailure naming `path` when it cannot be
/// written, or when no frame at all can be read.
SheetResult write_contact_sheet(const std::string& path, const std::vector<SheetFrame>& frames,
                                const SheetOptions& options, const DisplayTransform* exr_display);

}  // namespace dermis
