#pragma once
/// `dermis seams SHOT.json`: finds the boundaries that different objects of a shot share,
/// renders one frame, measures each seam's contrast against one smooth fit of the bands on
/// both sides of it, beyond the subsurface profile's reach across the cut (src/tools/seams.h),
/// and reports which seams show. The acceptance test of an asset made of several meshes
/// whose subsurface light must blur across the cuts.

#include "src/app/cli.h"

namespace dermis {

/// Exit status of `dermis seams` when some seam is visible.
inline constexpr int kExitSeamVisible = 3;

/// Runs the command: 0 when no seam is visible, 3 when one is, 2 for bad input, 1 when the
/// render or the report fails. The table goes to stdout, errors to stderr.
int run_seams(const SeamsCommand& cmd);

}  // namespace dermis
