#pragma once
/// `dermis seams SHOT.json`: finds the boundaries that different objects of a shot share,
/// renders one frame, measures each seam's contrast against bands parallel to it
/// (src/tools/seams.h) and reports which seams show. The acceptance test of an asset made
/// of several meshes whose subsurface light must blur across the cuts.

#include <optional>
#include <string>

namespace dermis {

struct SeamsCommand {
  std::string shot;
  std::optional<int> frame;          ///< default: the shot's first frame
  std::optional<int> spp;            ///< default: the shot's
  std::optional<int> width, height;  ///< default: the shot's resolution
  std::string report;                ///< overlay PNG; empty = <frame output>.seams.png
  double z = 4;                      ///< a seam with |z| >= this (and the contrast below) is visible
  double min_contrast = 0.01;        ///< ... and with |contrast| / reference >= this
  float band = 2;                    ///< seam band half-width in pixels
  double tolerance = 1e-4;           ///< boundary matching, relative to the scene's diagonal
  int threads = 0;
  bool quiet = false;
};

/// Exit status of `dermis seams` when some seam is visible.
inline constexpr int kExitSeamVisible = 3;

/// Runs the command: 0 when no seam is visible, 3 when one is, 2 for bad input, 1 when the
/// render or the report fails. The table goes to stdout, errors to stderr.
int run_seams(const SeamsCommand& cmd);

}  // namespace dermis
