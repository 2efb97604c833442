#pragma once
/// The batch frame loop: render each frame of a range and write its EXR and PNG preview.

#include "src/app/cli.h"

namespace dermis {

/// Returns the process exit code: 0 ok, 1 render failure, 2 bad input. Errors are
/// printed to stderr.
int run_render(const RenderCommand& cmd);

}  // namespace dermis
