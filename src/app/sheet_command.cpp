// `dermis contact-sheet PATTERN -o SHEET.png`: the frames of a pattern in one PNG grid.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "src/app/batch.h"
#include "src/app/frame_files.h"
#include "src/app/frame_list.h"
#include "src/app/preflight.h"
#include "src/core/error.h"
#include "src/io/color.h"
#include "src/io/contact_sheet.h"

namespace fs = std::filesystem;

namespace dermis {

int run_contact_sheet(const ContactSheetCommand& cmd) {
  try {
    const std::string pattern = normalize_frame_pattern(cmd.pattern);
    const std::string ext = fs::path(cmd.output).extension().string();
    if (ext != ".png" && ext != ".PNG")
      throw Error("", "--output", "the contact sheet is a PNG: \"" + cmd.output + "\" must end in \".png\"");
    if (pattern.find('#') == std::string::npos)
      throw Error("", "pattern", "\"" + cmd.pattern + "\" has no frame field ('####' or %04d)");
    std::vector<int> frames = cmd.frames.empty() ? frames_on_disk(pattern, "pattern") : cmd.frames;
    if (frames.empty()) throw Error("", "pattern", "no frames match \"" + cmd.pattern + "\"");
    std::vector<SheetFrame> cells;
    std::vector<int> missing;
    bool needs_display = false;
    for (int f : frames) {
      std::string src = sheet_source(pattern, f);
      if (src.empty()) missing.push_back(f);
      needs_display = needs_display || fs::path(src).extension() == ".exr";
      cells.push_back({f, src});
    }
    std::optional<DisplayTransform> display;
    if (needs_display) display.emplace(ColorDesc{});
    SheetOptions so;
    so.columns = cmd.columns;
    so.tile_width = cmd.tile_width;
    so.title = fs::path(pattern).filename().string() + "  frames " + format_frame_list(frames);
    SheetResult r = write_contact_sheet(cmd.output, cells, so, display ? &*display : nullptr);
    if (!r.warning.empty()) std::fprintf(stderr, "dermis: warning: %s\n", r.warning.c_str());
    std::printf("dermis: wrote contact sheet %s (%d frames)\n", cmd.output.c_str(), r.tiles);
    missing.insert(missing.end(), r.unreadable.begin(), r.unreadable.end());
    std::sort(missing.begin(), missing.end());
    if (missing.empty()) return kExitOk;
    std::fprintf(stderr, "dermis: contact sheet: %zu of %zu frames missing or unreadable: %s\n", missing.size(),
                 frames.size(), format_frame_list(missing).c_str());
    return kExitRenderFailure;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis: contact sheet failed: %s\n", e.what());
    return kExitRenderFailure;
  }
}

}  // namespace dermis
