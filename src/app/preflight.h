#pragma once
/// The checks that run before the first sample of the first frame of a batch render, so
/// that bad input stops the run before anything is written (not after frame 37):
///  - the output pattern: ends in ".exr", has or gets a frame number, names a file (not a
///    folder), its folders can be created and written, no folder or special file sits at
///    a final name (EXR or PNG preview) of any requested frame;
///  - every input file any requested frame needs (RequiredInput, one list with one check
///    per kind): meshes, every frame of a mesh or cage sequence that the frames' shutter
///    (or the motion AOV's +-0.5 frame span) touches, environment maps; each must be a
///    regular file and parse; every cage's topology and tags are checked, every frame of a
///    cage sequence must match the first one's topology, UVs and tags, and the triangle
///    budget is estimated;
///  - the frame buffers' memory against the budget, before anything is allocated.
/// All problems are collected and thrown together as one dermis::Error.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "src/core/error.h"
#include "src/scene/shot.h"

namespace dermis {

class SceneCache;

/// The files of one frame.
struct FrameFiles {
  int frame = 0;
  std::string exr;
  std::string png;  ///< empty without previews
};

/// Where a batch render writes.
struct OutputPlan {
  std::string pattern;  ///< normalized: '#' runs for the frame (%04d and %d converted)
  std::vector<FrameFiles> frames;
  std::string stats;          ///< JSON lines, one record per rendered frame
  std::string contact_sheet;  ///< PNG
};

/// Turns printf-style frame fields ("%04d", "%d") into '#' runs of the same padding.
std::string normalize_frame_pattern(const std::string& pattern);

/// The output files of `frames` for an output pattern (already resolved). `origin` names
/// where the pattern came from in messages: an option ("--output") or a shot file and
/// pointer ("shot.json", "/render/output"). Throws Error for a pattern that does not end in
/// ".exr" or has no file name. Touches nothing on disk.
OutputPlan plan_outputs(const std::string& pattern, const std::vector<int>& frames, bool preview,
                        const ErrorEntry& origin);

/// One input file that some frame needs.
struct RequiredInput {
  enum class Kind { Mesh, Cage, CageSequenceFrame, MeshSequenceFrame, Image };
  Kind kind = Kind::Mesh;
  std::string path;        ///< resolved
  std::string shot;        ///< the shot file that asks for it
  std::string location;    ///< JSON pointer there ("/objects/2/mesh")
  int object = -1;         ///< index into Shot::objects, or -1
  int sequence_frame = 0;  ///< for sequence frames: the frame number of the file
};

/// Every input file that rendering `frames` of `shot` reads, in shot order, each once.
/// New kinds of inputs (textures) are added here and in check_inputs.
std::vector<RequiredInput> required_inputs(const Shot& shot, const std::vector<int>& frames);

struct PreflightOptions {
  std::vector<int> frames;
  bool preview = true;
  uint64_t memory_budget = 0;    ///< bytes for the frame buffers; 0 = no check
  std::string budget_origin;     ///< "half of this machine's 23.4 GiB", for the message
  ErrorEntry output_origin;      ///< see plan_outputs
  ErrorEntry resolution_origin;  ///< "--res" or the shot's "/render/resolution"
};

/// Runs every check above and returns the output plan. Environment maps read here are
/// kept in `cache` (when given) for the frames. Throws Error listing every problem.
OutputPlan preflight(const Shot& shot, const PreflightOptions& options, SceneCache* cache);

/// Bytes the frame buffers of a width x height frame with `channels` channels need at
/// their peak (the film, the EXR's storage copy, the display image and its float copy).
uint64_t frame_buffer_bytes(int width, int height, int channels);

/// Half of the smaller of the machine's physical memory and the process's cgroup limit;
/// `origin` describes it for messages.
uint64_t default_memory_budget(std::string& origin);

/// "1.5 GiB", "512 MiB", "12 KiB", "100 B".
std::string format_bytes(uint64_t bytes);

}  // namespace dermis
