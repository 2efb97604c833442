#pragma once
/// The batch frame loop of `dermis render`: load and check the shot (the preflight of
/// src/app/preflight.h) before anything is written, then render each requested frame,
/// reusing across frames what did not change (src/render/scene_cache.h), and write its EXR
/// and PNG preview together under temporary names renamed when complete; a stats record
/// per frame (JSON lines), resume, clean stops on SIGINT/SIGTERM, a summary naming failed
/// frames, and a contact sheet of a multi-frame render.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/app/cli.h"
#include "src/app/preflight.h"
#include "shading/material/material.h"
#include "src/io/color.h"
#include "src/scene/shot.h"

namespace dermis {

class SceneCache;
class TextureSystem;

/// A shot loaded with the command line's overrides and checked by the preflight.
struct PreparedShot {
  Shot shot;
  std::vector<int> frames;  ///< ascending
  OutputPlan plan;
  DisplayTransform display;
  std::shared_ptr<TextureSystem> textures;  ///< every texture of the shot, opened
  std::vector<Material> materials;          ///< built once for every frame; textures point into `textures`
};

/// Loads `shot_path` (a regular file), applies `o` (frames before validation), builds the
/// materials and runs the preflight: nothing is written. Throws dermis::Error listing
/// every problem.
PreparedShot prepare_shot(const std::string& shot_path, const RenderOverrides& o, bool preview,
                          std::optional<uint64_t> max_memory, SceneCache* cache);

/// Exit statuses of `dermis render` (docs/batch.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitRenderFailure = 1;  ///< some frame failed to render or write
inline constexpr int kExitBadInput = 2;       ///< bad shot, input file, option or output path
// Interrupted: 128 + the signal, 130 for SIGINT and 143 for SIGTERM.

/// Runs the command; returns the exit status. Errors are printed to stderr.
int run_render(const RenderCommand& cmd);

/// `dermis contact-sheet`: returns 0, 1 when a requested frame is missing or unreadable
/// (the sheet is still written, with those cells marked), 2 for bad usage or no frame.
int run_contact_sheet(const ContactSheetCommand& cmd);

}  // namespace dermis
