#include "src/app/cli.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "src/app/frame_list.h"
#include "src/core/version.h"

namespace dermis {

namespace {

const std::vector<std::string> kCommands = {"render", "contact-sheet", "farm", "seams"};
const std::vector<std::string> kFarmCommands = {"submit", "status"};

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// "unknown subcommand 'rendr', did you mean 'render'?" (or the list of valid names when
/// none is near).
std::string unknown_command(const std::string& what, const std::string& given, const std::vector<std::string>& names) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const std::string& n : names) {
    size_t d = edit_distance(given, n);
    if (d < best_d) best_d = d, best = n;
  }
  // why: a third of the name (at least 2 edits) catches typos and transpositions without
  // suggesting 'farm' for any four-letter word.
  std::string msg = "dermis: unknown " + what + " '" + given + "'";
  if (best_d <= std::max<size_t>(2, best.size() / 3)) return msg + ", did you mean '" + best + "'?";
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return msg + " (expected one of: " + list + ")";
}

/// Index of the first argument at or after `from` that is not an option (a subcommand
/// name), or npos. Only the top-level flags can precede a subcommand.
size_t first_positional(const std::vector<std::string>& args, size_t from) {
  for (size_t i = from; i < args.size(); ++i)
    if (args[i].empty() || args[i][0] != '-') return i;
  return std::string::npos;
}

/// A decimal integer in [lo, hi]; appends a message naming `option` to `errors` otherwise.
template <class T>
std::optional<T> parse_integer(const std::string& option, const std::string& text, T lo, T hi,
                               std::vector<std::string>& errors, const std::string& meaning = "") {
  T v{};
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi) + meaning;
  if (ec == std::errc() && ptr == text.data() + text.size() && !text.empty()) {
    if (v >= lo && v <= hi) return v;
    if (v < lo && hi > lo + 1000)
      errors.push_back(option + ": must be at least " + std::to_string(lo) + meaning + ", got " + text);
    else
      errors.push_back(option + ": " + text + " is out of range (expected " + range + ")");
    return std::nullopt;
  }
  if (ec == std::errc::result_out_of_range)
    errors.push_back(option + ": " + text + " is out of range (expected " + range + ")");
  else
    errors.push_back(option + ": expected an integer from " + range + ", got \"" + text + "\"");
  return std::nullopt;
}

/// The render options shared by `render` and `farm submit`, as typed.
struct RawRenderOptions {
  std::string output, spp, res, frames, seed, threads;
  CLI::Option *o_output = nullptr, *o_spp = nullptr, *o_res = nullptr, *o_frames = nullptr, *o_seed = nullptr,
              *o_threads = nullptr;
  bool no_preview = false;
};

void add_render_options(CLI::App* app, RawRenderOptions& r, bool frames_required) {
  r.o_output = app->add_option("-o,--output", r.output,
                               "Output pattern ending in .exr; '####' or %04d is the frame (overrides render.output)");
  r.o_spp = app->add_option("--spp", r.spp, "Samples per pixel (1 to " + std::to_string(kMaxSpp) + ")");
  r.o_res = app->add_option("--res", r.res, "Resolution WxH, e.g. 960x540");
  r.o_frames = app->add_option("--frames", r.frames, "Frames: 1-48, 1-48x2 (every 2nd), 1,5,9-12");
  if (frames_required) r.o_frames->required();
  r.o_seed = app->add_option("--seed", r.seed, "Random seed (0 to 2^64-1)");
  r.o_threads = app->add_option("--threads", r.threads, "Worker threads (0 = all cores)");
  app->add_flag("--no-preview", r.no_preview, "Do not write PNG previews");
}

/// Validates the typed options into overrides; every problem goes to `errors`.
RenderOverrides to_overrides(const RawRenderOptions& r, int& threads, std::vector<std::string>& errors) {
  RenderOverrides o;
  if (r.o_output->count()) {
    if (r.output.empty())
      errors.push_back("--output: empty path");
    else
      o.output = r.output;
  }
  if (r.o_spp->count()) o.spp = parse_integer<int>("--spp", r.spp, 1, kMaxSpp, errors);
  if (r.o_res->count()) {
    size_t x = r.res.find('x');
    std::vector<std::string> sub;
    std::optional<int> w, h;
    if (x != std::string::npos) {
      w = parse_integer<int>("--res", r.res.substr(0, x), 1, kMaxResolution, sub);
      h = parse_integer<int>("--res", r.res.substr(x + 1), 1, kMaxResolution, sub);
    }
    if (w && h) {
      o.width = w;
      o.height = h;
    } else {
      errors.push_back("--res: expected WxH with W and H from 1 to " + std::to_string(kMaxResolution) + ", got \"" +
                       r.res + "\"");
    }
  }
  if (r.o_frames->count()) {
    std::string why;
    if (auto f = parse_frame_list(r.frames, why)) {
      o.frames = std::move(*f);
      o.frames_text = r.frames;
    } else {
      errors.push_back("--frames: " + why);
    }
  }
  if (r.o_seed->count())
    o.seed = parse_integer<uint64_t>("--seed", r.seed, 0, std::numeric_limits<uint64_t>::max(), errors);
  if (r.o_threads->count())
    threads = parse_integer<int>("--threads", r.threads, 0, kMaxThreads, errors, " (0 = all cores)").value_or(0);
  return o;
}

ParseResult usage_error(const std::vector<std::string>& errors) {
  ParseResult r;
  r.exit_code = 2;
  for (const std::string& e : errors) r.err += (e.rfind("dermis", 0) == 0 ? "" : "dermis: ") + e + "\n";
  return r;
}

}  // namespace

std::optional<uint64_t> parse_byte_size(const std::string& text) {
  if (text.empty()) return std::nullopt;
  double v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::fixed);
  if (ec != std::errc() || !(v >= 0)) return std::nullopt;
  std::string unit(ptr, text.data() + text.size());
  double scale = 1;
  if (unit == "" || unit == "B")
    scale = 1;
  else if (unit == "K" || unit == "KB" || unit == "KiB")
    scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MiB")
    scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GiB")
    scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TiB")
    scale = 1024.0 * 1024 * 1024 * 1024;
  else
    return std::nullopt;
  double bytes = v * scale;
  if (!(bytes <= std::ldexp(1.0, 62))) return std::nullopt;
  return uint64_t(bytes);
}

ParseResult parse_cli(const std::vector<std::string>& args) {
  // Misspelt subcommands get a hint before CLI11 sees them ("a subcommand is required"
  // would not say what is wrong).
  size_t cmd = first_positional(args, 0);
  if (cmd != std::string::npos) {
    if (std::find(kCommands.begin(), kCommands.end(), args[cmd]) == kCommands.end())
      return usage_error({unknown_command("subcommand", args[cmd], kCommands)});
    if (args[cmd] == "farm") {
      size_t sub = first_positional(args, cmd + 1);
      if (sub != std::string::npos &&
          std::find(kFarmCommands.begin(), kFarmCommands.end(), args[sub]) == kFarmCommands.end())
        return usage_error({unknown_command("farm subcommand", args[sub], kFarmCommands)});
    }
  }

  CLI::App app{"Dermis: a CPU path tracer for animated shots with subsurface scattering."};
  app.name("dermis");
  app.set_version_flag("--version", std::string("dermis ") + kVersion);
  app.require_subcommand(1);

  RenderCommand render_cmd;
  RawRenderOptions render_raw;
  std::string max_memory;
  auto* render = app.add_subcommand("render", "Render the frames of a shot file to EXR (and PNG previews).");
  render->add_option("shot", render_cmd.shot, "Shot file (JSON, docs/scene-format.md)")->required();
  add_render_options(render, render_raw, false);
  render->add_flag("--quiet", render_cmd.quiet, "No progress output");
  render->add_flag("--resume", render_cmd.resume, "Skip frames whose EXR is complete; re-render broken ones");
  bool no_sheet = false;
  render->add_flag("--no-contact-sheet", no_sheet, "No contact sheet after a multi-frame render");
  auto* o_mem = render->add_option("--max-memory", max_memory,
                                   "Memory budget of the frame buffers, e.g. 8G (default: half the machine's memory)");

  ContactSheetCommand sheet_cmd;
  std::string sheet_columns, sheet_width, sheet_frames;
  auto* sheet = app.add_subcommand("contact-sheet", "One PNG grid of a sequence's display images, with frame numbers.");
  sheet->add_option("pattern", sheet_cmd.pattern, "The frames' EXR or PNG pattern ('####' or %04d)")->required();
  sheet->add_option("-o,--output", sheet_cmd.output, "The sheet (PNG)")->required();
  auto* o_cols = sheet->add_option("--columns", sheet_columns, "Columns (default: about square)");
  auto* o_width = sheet->add_option("--tile-width", sheet_width, "Thumbnail width in pixels (default: automatic)");
  auto* o_sframes = sheet->add_option("--frames", sheet_frames, "Frames expected; missing ones are reported");

  auto* farm = app.add_subcommand("farm", "Render on a Slurm cluster.");
  farm->require_subcommand(1);
  FarmSubmitCommand submit_cmd;
  RawRenderOptions submit_raw;
  std::string chunk;
  auto* submit = farm->add_subcommand("submit", "Submit a shot as a Slurm job array and a final contact-sheet job.");
  submit->add_option("shot", submit_cmd.shot, "Shot file")->required();
  add_render_options(submit, submit_raw, true);
  auto* o_chunk = submit->add_option("--chunk", chunk, "Frames per array task (default 8)");
  submit->add_option("--partition", submit_cmd.partition, "Slurm partition (default: the cluster's)");
  submit->add_option("--time", submit_cmd.time, "Time limit per task, Slurm syntax (e.g. 1:00:00)");
  submit->add_option("--farm-dir", submit_cmd.farm_dir,
                     "Folder for scripts, logs and manifest (default: beside frames)");
  submit->add_option("--dermis-bin", submit_cmd.dermis_bin,
                     "The dermis executable the tasks run (default: this one; it must be visible to the nodes)");
  submit->add_flag("--dry-run", submit_cmd.dry_run, "Write the scripts and print the sbatch commands only");
  FarmStatusCommand status_cmd;
  auto* status = farm->add_subcommand("status", "Done, running and failed frames of a submitted job.");
  status->add_option("job", status_cmd.job, "The array job id printed by 'farm submit'")->required();
  status->add_option("--manifest", status_cmd.manifest, "The submission's manifest.json (default: found via Slurm)");

  SeamsCommand seams_cmd;
  std::string seams_frame, seams_spp, seams_res, seams_threads;
  auto* seams = app.add_subcommand("seams", "Find the seams between objects, render a frame and report which show.");
  seams->footer(
      "Each seam's contrast: the seam band is the pixels within h of the seam, h the larger of --band and the\n"
      "subsurface profile's reach across a cut in pixels (where a split set darkens both sides). Per stretch of\n"
      "seam, one fit of both sides (an intercept per object, a slope and a curvature in the signed distance to\n"
      "the seam shared across the cut) to the pixels h to h + max(3 bands, 1.5 h) off it is interpolated over\n"
      "the seam band; the contrast is the seam band's mean luminance minus that fit, relative to the fit, so that\n"
      "shading that curves across a cut or a colour step is no seam and a dip or a line at the cut is. Its\n"
      "standard error comes from the per-pixel variance of two independent half-sample renders plus the fit's own\n"
      "lack of fit; the stretches are combined by inverse variance. Visible: |z| >= --z and |contrast| >=\n"
      "--min-contrast. Exit 0: none visible, 3: some, 2: bad input, 1: render failed. See\n"
      "docs/scene-format.md#checking-seams-between-meshes.");
  seams->add_option("shot", seams_cmd.shot, "Shot file (JSON, docs/scene-format.md)")->required();
  auto* o_sframe = seams->add_option("--frame", seams_frame, "Frame to render (default: the shot's first)");
  auto* o_sspp = seams->add_option("--spp", seams_spp, "Samples per pixel");
  auto* o_sres = seams->add_option("--res", seams_res, "Resolution WxH");
  seams->add_option("-o,--output", seams_cmd.report, "Overlay PNG (default: the frame's output with .seams.png)");
  seams->add_option("--z", seams_cmd.z, "z-score from which a seam is visible (default 4)")->check(CLI::PositiveNumber);
  seams->add_option("--min-contrast", seams_cmd.min_contrast,
                    "Contrast (seam band vs the fit, relative) from which a seam is visible (default 0.01)")
      ->check(CLI::NonNegativeNumber);
  seams->add_option("--band", seams_cmd.band, "Least seam band half-width in pixels (the profile's reach across the cut widens it; default 2)")->check(CLI::Range(0.5, 64.0));
  seams->add_option("--tolerance", seams_cmd.tolerance,
                    "Boundary matching tolerance relative to the scene size (default 1e-4)")
      ->check(CLI::Range(1e-9, 0.1));
  auto* o_sthreads = seams->add_option("--threads", seams_threads, "Worker threads (0 = all cores)");
  seams->add_flag("--quiet", seams_cmd.quiet, "No progress output");

  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 consumes from the back
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    int code = app.exit(e, out, err);
    ParseResult r;
    r.exit_code = code == 0 ? 0 : 2;
    r.out = out.str();
    r.err = err.str();
    return r;
  }

  std::vector<std::string> errors;
  ParseResult r;
  if (render->parsed()) {
    render_cmd.overrides = to_overrides(render_raw, render_cmd.threads, errors);
    render_cmd.preview = !render_raw.no_preview;
    render_cmd.contact_sheet = !no_sheet;
    if (o_mem->count()) {
      render_cmd.max_memory = parse_byte_size(max_memory);
      if (!render_cmd.max_memory || *render_cmd.max_memory == 0)
        errors.push_back("--max-memory: expected a size such as 512M or 8G, got \"" + max_memory + "\"");
    }
    r.command = std::move(render_cmd);
  } else if (sheet->parsed()) {
    if (o_cols->count())
      sheet_cmd.columns = parse_integer<int>("--columns", sheet_columns, 1, 1000, errors).value_or(0);
    if (o_width->count())
      sheet_cmd.tile_width = parse_integer<int>("--tile-width", sheet_width, 16, 4096, errors).value_or(0);
    if (o_sframes->count()) {
      std::string why;
      if (auto f = parse_frame_list(sheet_frames, why))
        sheet_cmd.frames = std::move(*f);
      else
        errors.push_back("--frames: " + why);
    }
    r.command = std::move(sheet_cmd);
  } else if (submit->parsed()) {
    submit_cmd.overrides = to_overrides(submit_raw, submit_cmd.threads, errors);
    submit_cmd.preview = !submit_raw.no_preview;
    if (o_chunk->count()) submit_cmd.chunk = parse_integer<int>("--chunk", chunk, 1, 100000, errors).value_or(8);
    r.command = std::move(submit_cmd);
  } else if (status->parsed()) {
    r.command = std::move(status_cmd);
  } else if (seams->parsed()) {
    if (o_sframe->count())
      seams_cmd.frame = parse_integer<int>("--frame", seams_frame, -(1 << 30), 1 << 30, errors);
    if (o_sspp->count()) seams_cmd.spp = parse_integer<int>("--spp", seams_spp, 1, kMaxSpp, errors);
    if (o_sres->count()) {
      size_t x = seams_res.find('x');
      std::vector<std::string> sub;
      std::optional<int> w, h;
      if (x != std::string::npos) {
        w = parse_integer<int>("--res", seams_res.substr(0, x), 1, kMaxResolution, sub);
        h = parse_integer<int>("--res", seams_res.substr(x + 1), 1, kMaxResolution, sub);
      }
      if (w && h) {
        seams_cmd.width = w;
        seams_cmd.height = h;
      } else {
        errors.push_back("--res: expected WxH with W and H from 1 to " + std::to_string(kMaxResolution) + ", got \"" +
                         seams_res + "\"");
      }
    }
    if (o_sthreads->count())
      seams_cmd.threads =
          parse_integer<int>("--threads", seams_threads, 0, kMaxThreads, errors, " (0 = all cores)").value_or(0);
    r.command = std::move(seams_cmd);
  }
  if (!errors.empty()) return usage_error(errors);
  return r;
}

}  // namespace dermis
