#pragma once
/// Rendering on a Slurm cluster, driven through its command-line tools (sbatch, scontrol,
/// squeue): a shot's frames become one job array (a task per chunk of frames, each task
/// `dermis render --frames <chunk> --resume`, requeued once when it fails) and a finishing
/// job that runs after the array, whatever its outcome, and builds the contact sheet and
/// lists missing frames. The shot is checked (the whole preflight) before anything is
/// queued. docs/batch.md describes the files and the exit statuses.

#include <string>
#include <vector>

#include "src/app/cli.h"

namespace dermis {

/// `dermis farm submit`: 0 submitted (or written, with --dry-run), 1 sbatch failed, 2 bad
/// input or usage.
int run_farm_submit(const FarmSubmitCommand& cmd);

/// `dermis farm status`: 0 all frames done, 1 some frame failed or is missing and nothing
/// is left to run, 3 still pending or running, 2 bad usage (unknown job, no manifest).
int run_farm_status(const FarmStatusCommand& cmd);

/// `text` quoted for a POSIX shell ('...' with embedded quotes escaped).
std::string shell_quote(const std::string& text);

/// Runs `argv` (no shell) and captures its stdout (and stderr into `err`); returns the exit
/// status, or -1 when it cannot be started.
int run_capture(const std::vector<std::string>& argv, std::string& out, std::string& err);

/// The array task ids of a Slurm "ArrayTaskId" value: "3", "0-7", "1,3-5", "0-9%2".
std::vector<int> parse_slurm_task_ids(const std::string& value);

}  // namespace dermis
