// dermis: the command-line entry point. Parses arguments and hands over to the batch loop.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "src/app/batch.h"
#include "src/app/seams.h"
#include "src/core/version.h"

namespace {

/// "A-B" or "A" into a frame range; false when malformed.
bool parse_frames(const std::string& s, int& a, int& b) {
  try {
    size_t dash = s.find('-', 1);
    size_t used = 0;
    a = std::stoi(s.substr(0, dash), &used);
    if (used != (dash == std::string::npos ? s.size() : dash)) return false;
    if (dash == std::string::npos) {
      b = a;
      return true;
    }
    std::string rest = s.substr(dash + 1);
    b = std::stoi(rest, &used);
    return used == rest.size() && b >= a;
  } catch (...) {
    return false;
  }
}

bool parse_res(const std::string& s, int& w, int& h) {
  return std::sscanf(s.c_str(), "%dx%d", &w, &h) == 2 && w > 0 && h > 0 &&
         s.find_first_not_of("0123456789x") == std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Dermis: a CPU path tracer for animated shots with subsurface scattering."};
  app.set_version_flag("--version", std::string("dermis ") + dermis::kVersion);
  app.require_subcommand(1);
  dermis::RenderCommand cmd;
  std::string output, frames, res;
  int spp = 0;
  long long seed = -1;
  auto* render = app.add_subcommand("render", "Render the frames of a shot file to EXR (and PNG previews).");
  render->add_option("shot", cmd.shot, "Shot file (JSON, docs/scene-format.md)")->required();
  render->add_option("-o,--output", output, "Output pattern, '####' is the frame number (overrides render.output)");
  render->add_option("--spp", spp, "Samples per pixel")->check(CLI::PositiveNumber);
  render->add_option("--res", res, "Resolution WxH, e.g. 960x540");
  render->add_option("--frames", frames, "Frame range A-B or a single frame");
  render->add_option("--threads", cmd.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  render->add_option("--seed", seed, "Random seed")->check(CLI::NonNegativeNumber);
  render->add_flag("--quiet", cmd.quiet, "No progress output");
  render->add_flag("!--no-preview", cmd.preview, "Do not write PNG previews");
  dermis::SeamsCommand seams;
  std::string seams_res;
  int seams_frame = 0, seams_spp = 0;
  auto* sc = app.add_subcommand("seams", "Find the seams between objects, render a frame and report which show.");
  sc->add_option("shot", seams.shot, "Shot file (JSON, docs/scene-format.md)")->required();
  sc->add_option("--frame", seams_frame, "Frame to render (default: the shot's first)");
  sc->add_option("--spp", seams_spp, "Samples per pixel")->check(CLI::PositiveNumber);
  sc->add_option("--res", seams_res, "Resolution WxH");
  sc->add_option("-o,--output", seams.report, "Overlay PNG (default: the frame's output with .seams.png)");
  sc->add_option("--z", seams.z, "z-score from which a seam is visible (default 4)")->check(CLI::PositiveNumber);
  sc->add_option("--min-contrast", seams.min_contrast, "Relative contrast from which a seam is visible (default 0.01)")
      ->check(CLI::NonNegativeNumber);
  sc->add_option("--band", seams.band, "Seam band half-width in pixels (default 2)")->check(CLI::Range(0.5, 64.0));
  sc->add_option("--tolerance", seams.tolerance,
                 "Boundary matching tolerance relative to the scene size (default 1e-4)")
      ->check(CLI::Range(1e-9, 0.1));
  sc->add_option("--threads", seams.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  sc->add_flag("--quiet", seams.quiet, "No progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;  // usage errors exit 2
  }
  if (sc->parsed()) {
    if (sc->count("--frame")) seams.frame = seams_frame;
    if (seams_spp > 0) seams.spp = seams_spp;
    if (!seams_res.empty()) {
      int w, h;
      if (!parse_res(seams_res, w, h)) {
        std::fprintf(stderr, "dermis: --res: expected WxH with positive integers, got \"%s\"\n", seams_res.c_str());
        return 2;
      }
      seams.width = w;
      seams.height = h;
    }
    return dermis::run_seams(seams);
  }
  if (!output.empty()) cmd.output = output;
  if (spp > 0) cmd.spp = spp;
  if (seed >= 0) cmd.seed = uint64_t(seed);
  if (!res.empty()) {
    int w, h;
    if (!parse_res(res, w, h)) {
      std::fprintf(stderr, "dermis: --res: expected WxH with positive integers, got \"%s\"\n", res.c_str());
      return 2;
    }
    cmd.width = w;
    cmd.height = h;
  }
  if (!frames.empty()) {
    int a, b;
    if (!parse_frames(frames, a, b)) {
      std::fprintf(stderr, "dermis: --frames: expected A-B with A <= B (or one frame), got \"%s\"\n", frames.c_str());
      return 2;
    }
    cmd.frame_start = a;
    cmd.frame_end = b;
  }
  return dermis::run_render(cmd);
}
