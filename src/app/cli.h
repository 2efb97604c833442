#pragma once
/// The command line of `dermis` as a pure function: arguments in, a command (or the text
/// to print and the exit status) out. No I/O, no exit, no global state, so that it can be
/// unit-tested and fuzzed.
///
///   dermis render SHOT.json [-o PATTERN] [--spp N] [--res WxH] [--frames LIST] ...
///   dermis contact-sheet PATTERN -o SHEET.png [--columns N] [--frames LIST]
///   dermis farm submit SHOT.json --frames LIST [--chunk N] [--partition P] [--time T] [--dry-run]
///   dermis farm status JOBID [--manifest FILE]
///   dermis seams SHOT.json [--frame F] [--spp N] [--res WxH] [-o OVERLAY.png] ...

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace dermis {

/// Largest accepted values of the numeric options (what the renderer can represent and a
/// sane upper bound for typos): spp counts samples in 32-bit indices and float weights.
inline constexpr int kMaxSpp = 1 << 24;
inline constexpr int kMaxResolution = 65536;  ///< per side, as the shot format allows
inline constexpr int kMaxThreads = 4096;

/// The settings of one render that the command line can override.
struct RenderOverrides {
  std::optional<std::string> output;  ///< output pattern, relative to the working directory
  std::optional<int> spp;
  std::optional<int> width, height;
  std::optional<uint64_t> seed;
  std::vector<int> frames;  ///< ascending; empty = the shot's own range
  std::string frames_text;  ///< --frames as given (for messages)
};

struct RenderCommand {
  std::string shot;
  RenderOverrides overrides;
  int threads = 0;  ///< 0 = all cores
  bool quiet = false;
  bool preview = true;                 ///< a PNG display image beside each EXR
  bool resume = false;                 ///< skip frames whose EXR is already complete
  bool contact_sheet = true;           ///< a contact sheet after a multi-frame render
  std::optional<uint64_t> max_memory;  ///< bytes; unset = half the machine's memory
};

struct ContactSheetCommand {
  std::string pattern;      ///< frames' EXR or PNG pattern ('#' or %0Nd)
  std::string output;       ///< the sheet (PNG)
  int columns = 0;          ///< 0 = about square
  int tile_width = 0;       ///< thumbnail width in pixels; 0 = automatic
  std::vector<int> frames;  ///< frames expected (missing ones are reported); empty = found on disk
};

struct FarmSubmitCommand {
  std::string shot;
  RenderOverrides overrides;  ///< passed on to every task's `dermis render`
  int chunk = 8;              ///< frames per array task
  std::string partition;      ///< empty = the cluster's default
  std::string time;           ///< per-task time limit (Slurm syntax), empty = none
  std::string farm_dir;       ///< where scripts, logs and the manifest go; empty = beside the frames
  std::string dermis_bin;     ///< the dermis the tasks run; empty = this executable
  int threads = 0;            ///< threads per task (0 = the CPUs Slurm gives the task)
  bool preview = true;
  bool dry_run = false;  ///< write the scripts and print the sbatch commands only
};

struct FarmStatusCommand {
  std::string job;       ///< the array job's id
  std::string manifest;  ///< the submission's manifest.json; empty = found through Slurm
};

/// `dermis seams` (src/app/seams.h).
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

using Command =
    std::variant<std::monostate, RenderCommand, ContactSheetCommand, FarmSubmitCommand, FarmStatusCommand, SeamsCommand>;

struct ParseResult {
  /// A command to run, or monostate when parsing ends the program (help, version, error).
  Command command;
  int exit_code = 0;  ///< for monostate: 0 after --help/--version, 2 for a usage error
  std::string out;    ///< text for stdout (help, version)
  std::string err;    ///< text for stderr (the error, naming the option)
};

/// Parses the arguments after the program name. Never throws for any input; every
/// malformed argument gives exit_code 2 and a message naming the option and what is
/// wrong (integers are range-checked without overflow; an unknown subcommand gets the
/// nearest known name as a hint).
ParseResult parse_cli(const std::vector<std::string>& args);

/// "8G", "512M", "1.5G", "4096" (bytes) into bytes (binary units); nothing for anything
/// else or above 2^62.
std::optional<uint64_t> parse_byte_size(const std::string& text);

}  // namespace dermis
