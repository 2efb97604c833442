#include "src/app/batch.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>

#include "src/app/frame_list.h"
#include "src/app/preflight.h"
#include "src/app/progress.h"
#include "src/app/signals.h"
#include "src/core/error.h"
#include "src/core/version.h"
#include "src/io/atomic_file.h"
#include "src/io/color.h"
#include "src/io/contact_sheet.h"
#include "src/io/exr_output.h"
#include "src/io/frame_check.h"
#include "src/io/image_input.h"
#include "src/io/texture_system.h"
#include "src/render/materials.h"
#include "src/render/renderer.h"
#include "src/render/scene_cache.h"
#include "src/scene/shot.h"

namespace fs = std::filesystem;

namespace dermis {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The shot file must be a regular file: opening a FIFO would block forever.
void check_shot_file(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return;  // the loader reports a missing file
  if (S_ISDIR(st.st_mode)) throw Error(path, "", "cannot open shot file: it is a folder");
  if (!S_ISREG(st.st_mode))
    throw Error(path, "",
                std::string("cannot open shot file: it is not a regular file (") +
                    (S_ISFIFO(st.st_mode) ? "a FIFO" : "a device or socket") + ")");
}

void apply_overrides(const RenderOverrides& o, Shot& shot) {
  RenderSettings& r = shot.render;
  if (o.output) r.output = fs::absolute(*o.output).string();
  if (o.spp) r.spp = *o.spp;
  if (o.width) r.width = *o.width;
  if (o.height) r.height = *o.height;
  if (o.seed) r.seed = *o.seed;
}

/// The peak resident memory since the last reset (Linux: VmHWM, reset through
/// /proc/self/clear_refs; without the reset it is the process's peak so far).
void reset_peak_memory() {
  int fd = ::open("/proc/self/clear_refs", O_WRONLY);
  if (fd < 0) return;
  ssize_t ignored = ::write(fd, "5", 1);
  (void)ignored;
  ::close(fd);
}

uint64_t peak_memory_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      uint64_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// One JSON object per line, appended with one write() per record so that the tasks of a
/// farm appending to one file do not interleave their lines.
class StatsLog {
 public:
  explicit StatsLog(std::string path) : path_(std::move(path)) {}
  void append(const nlohmann::json& record) {
    if (path_.empty()) return;
    const std::string line = record.dump() + "\n";
    std::error_code ec;
    fs::create_directories(fs::path(path_).parent_path(), ec);
    int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    bool ok = fd >= 0 && ::write(fd, line.data(), line.size()) == ssize_t(line.size());
    if (fd >= 0) ::close(fd);
    if (!ok && !warned_) {
      std::fprintf(stderr, "dermis: warning: cannot append to the stats file %s: %s\n", path_.c_str(),
                   std::strerror(errno));
      warned_ = true;
    }
  }

 private:
  std::string path_;
  bool warned_ = false;
};

/// A frame's PNG preview and EXR, renamed into place together (PNG first: a complete EXR
/// is what --resume trusts). Previews are opaque so that the environment shows as it
/// lights the shot; the EXR keeps the coverage alpha for compositing.
void write_frame(const FrameFiles& ff, Image& img, const ExrMetadata& md, const DisplayTransform& display) {
  AtomicCommitGroup group;
  if (!ff.png.empty()) {
    const int a = img.channel_index("A");
    const size_t npix = size_t(img.width) * img.height, nch = img.channels.size();
    std::vector<float> alpha(a >= 0 ? npix : 0);
    for (size_t i = 0; i < alpha.size(); ++i) {
      alpha[i] = img.pixels[i * nch + size_t(a)];
      img.pixels[i * nch + size_t(a)] = 1.0f;
    }
    struct Restore {  // why: the EXR below must get the coverage back, even on a throw
      Image& img;
      std::vector<float>& alpha;
      size_t nch;
      int a;
      ~Restore() {
        for (size_t i = 0; i < alpha.size(); ++i) img.pixels[i * nch + size_t(a)] = alpha[i];
      }
    } restore{img, alpha, nch, a};
    write_display_png(ff.png, img, display);
  }
  write_exr(ff.exr, img, md);
  throw_if_interrupted();  // a stop requested during the writes: keep nothing of this frame
  group.commit();
}

ExrMetadata frame_metadata(const Shot& shot, const RenderScene& scene, int f, double seconds) {
  ExrMetadata md;
  md.software = std::string("Dermis ") + kVersion;
  md.spp = shot.render.spp;
  md.render_seconds = seconds;
  md.world_to_camera = scene.camera->world_to_camera();
  md.world_to_ndc = scene.camera->world_to_ndc();
  md.world_to_camera_open = scene.camera->world_to_camera(0);
  md.world_to_camera_close = scene.camera->world_to_camera(1);
  md.shutter = {scene.camera->interval().open - float(f), scene.camera->interval().close - float(f)};
  md.extra.push_back({"dermis:shot", shot.path});
  md.extra.push_back({"dermis:seed", std::to_string(shot.render.seed)});
  md.extra.push_back({"dermis:frame", std::to_string(f)});
  return md;
}

/// Rebuilds a missing preview from a complete EXR (cheaper than rendering the frame).
void rebuild_preview(const FrameFiles& ff, const DisplayTransform& display) {
  Image img = read_image(ff.exr);
  if (int a = img.channel_index("A"); a >= 0)
    for (size_t i = 0; i < size_t(img.width) * img.height; ++i) img.pixels[i * 4 + size_t(a)] = 1.0f;
  write_display_png(ff.png, img, display);
}

struct FrameFailure {
  int frame;
  std::string message;
  bool bad_input;
};

}  // namespace

PreparedShot prepare_shot(const std::string& shot_path, const RenderOverrides& o, bool preview,
                          std::optional<uint64_t> max_memory, SceneCache* cache) {
  check_shot_file(shot_path);
  // A bad -o is reported with the shot's own errors, not after they are fixed.
  std::vector<ErrorEntry> early;
  if (o.output) try {
      plan_outputs(fs::absolute(*o.output).string(), {}, preview, ErrorEntry{"", "--output", ""});
    } catch (const Error& e) {
      early = e.entries();
    }
  // The command line's frames replace the shot's range before the loader validates.
  Shot shot;
  try {
    shot = load_shot(shot_path, o.frames);
  } catch (const Error& e) {
    early.insert(early.end(), e.entries().begin(), e.entries().end());
    throw Error(early);
  }
  apply_overrides(o, shot);
  std::vector<int> frames = o.frames;
  if (frames.empty()) {
    if (int64_t(shot.render.frame_end) - shot.render.frame_start >= int64_t(kMaxFrameCount))
      throw Error(shot.path, "/render/frames",
                  "more than " + std::to_string(kMaxFrameCount) + " frames; render a part with --frames");
    for (int f = shot.render.frame_start; f <= shot.render.frame_end; ++f) frames.push_back(f);
  }
  // The colour pipeline first: a wrong view name should not wait for the mesh checks.
  DisplayTransform display(shot.color, shot.path);
  PreflightOptions po;
  po.frames = frames;
  po.preview = preview;
  po.output_origin = o.output ? ErrorEntry{"", "--output", ""} : ErrorEntry{shot.path, "/render/output", ""};
  po.resolution_origin = o.width ? ErrorEntry{"", "--res", ""} : ErrorEntry{shot.path, "/render/resolution", ""};
  if (max_memory) {
    po.memory_budget = *max_memory;
    po.budget_origin = "--max-memory";
  } else {
    po.memory_budget = default_memory_budget(po.budget_origin);
  }
  OutputPlan plan = preflight(shot, po, cache);
  // Materials (and their textures) once per shot; geometry per frame. Every texture is
  // opened (and converted once into the cache) here, so that its problems stop the run
  // before any frame is written.
  auto textures = std::make_shared<TextureSystem>(texture_system_options(shot, display.config_path()));
  textures->open_all(shot.materials);
  std::vector<Material> materials = make_materials(shot.materials, textures->loader());
  return {std::move(shot), std::move(frames), std::move(plan), std::move(display), std::move(textures),
          std::move(materials)};
}

namespace {

class Batch {
 public:
  explicit Batch(const RenderCommand& cmd) : cmd_(cmd) {}
  int run();

 private:
  void remove_stale_temporaries();
  std::vector<size_t> frames_to_render();
  void render_one(size_t i, ShotClock& clock);
  void contact_sheet();
  int summary();

  const RenderCommand& cmd_;
  SceneCache cache_;
  Shot shot_;
  std::vector<int> frames_;
  std::optional<DisplayTransform> display_;
  std::shared_ptr<TextureSystem> textures_;  // before materials_: their textures point into it
  std::vector<Material> materials_;
  OutputPlan plan_;
  std::unique_ptr<RenderScene> scene_;  // kept across frames for a static shot
  bool animated_ = false;
  std::optional<StatsLog> stats_;
  std::vector<FrameFailure> failures_;
  int rendered_ = 0, skipped_ = 0;
  double render_seconds_ = 0, overhead_seconds_ = 0;
  Clock::time_point start_ = Clock::now();
};

void Batch::remove_stale_temporaries() {
  std::vector<std::string> finals;
  for (const FrameFiles& f : plan_.frames) {
    finals.push_back(f.exr);
    if (!f.png.empty()) finals.push_back(f.png);
  }
  finals.push_back(plan_.contact_sheet);
  std::vector<std::string> stale = stale_temporaries(finals);
  size_t removed = 0;
  for (const std::string& s : stale) {
    std::error_code ec;
    if (fs::remove(s, ec)) ++removed;
  }
  if (removed && !cmd_.quiet)
    std::printf("dermis: removed %zu stale temporar%s of an interrupted run (e.g. %s)\n", removed,
                removed == 1 ? "y" : "ies", stale[0].c_str());
}

std::vector<size_t> Batch::frames_to_render() {
  std::vector<size_t> todo;
  const std::vector<std::string> channels = frame_channels(shot_.render.aovs);
  for (size_t i = 0; i < plan_.frames.size(); ++i) {
    const FrameFiles& ff = plan_.frames[i];
    std::error_code ec;
    if (!cmd_.resume || !fs::exists(ff.exr, ec)) {
      todo.push_back(i);
      continue;
    }
    std::string problem = exr_frame_problem(ff.exr, shot_.render.width, shot_.render.height, channels);
    if (!problem.empty()) {
      std::printf("frame %d: %s %s: rendering it again\n", ff.frame, ff.exr.c_str(), problem.c_str());
      todo.push_back(i);
      continue;
    }
    ++skipped_;
    if (!ff.png.empty() && !fs::is_regular_file(ff.png, ec)) {
      try {
        rebuild_preview(ff, *display_);
        if (!cmd_.quiet) std::printf("frame %d: complete; rebuilt its missing preview %s\n", ff.frame, ff.png.c_str());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "dermis: frame %d: cannot rebuild the preview: %s\n", ff.frame, e.what());
      }
    }
  }
  if (cmd_.resume && !cmd_.quiet)
    std::printf("dermis: resuming: %d of %zu frames are complete, %zu to render\n", skipped_, plan_.frames.size(),
                todo.size());
  return todo;
}

void Batch::render_one(size_t i, ShotClock& clock) {
  const FrameFiles& ff = plan_.frames[i];
  const int f = ff.frame;
  const Clock::time_point t0 = Clock::now();
  reset_peak_memory();
  const size_t refinements_before = cache_.meshes().refinements();
  const std::string label =
      clock.total > 1 ? fmt::format("frame {} ({}/{})", f, clock.index + 1, clock.total) : fmt::format("frame {}", f);
  nlohmann::json record = {{"frame", f}, {"host", temp_host_name()}, {"pid", ::getpid()}, {"exr", ff.exr}};
  bool building = true;
  try {
    throw_if_interrupted();
    // A static shot is built once; an animated one per frame, reusing what did not change.
    if (!scene_ || animated_) {
      scene_.reset();  // why: free the previous frame's BVH before building the next
      scene_ = build_render_scene(
          shot_, f, [](const std::string& p) { return read_image(p); }, materials_, &cache_);
    }
    building = false;
    const double build_s = since(t0);
    clock.frame_overhead = build_s;
    Progress progress(label, cmd_.quiet, &clock);
    FrameOptions fo;
    fo.frame = f;
    fo.threads = cmd_.threads;
    fo.on_tile = [&](int d, int t) {
      progress.update(d, t);
      throw_if_interrupted();  // why: TBB cancels the other tiles and rethrows in this thread
    };
    FrameStats stats;
    Image img;
    try {
      const uint64_t lookups0 = textures_->lookups();
      img = render_frame(*scene_, fo, &stats);
      if (std::string e = textures_->first_lookup_error(); !e.empty())
        throw RenderFailure("texture lookups failed: " + e);
      const uint64_t texture_lookups = textures_->lookups() - lookups0;
      const Clock::time_point tw = Clock::now();
      write_frame(ff, img, frame_metadata(shot_, *scene_, f, stats.seconds), *display_);
      const double write_s = since(tw), total_s = since(t0);
      render_seconds_ += stats.seconds;
      overhead_seconds_ += total_s - stats.seconds;
      ++rendered_;
      record.update({{"status", "ok"},
                     {"seconds", total_s},
                     {"build_seconds", build_s},
                     {"render_seconds", stats.seconds},
                     {"write_seconds", write_s},
                     {"spp", shot_.render.spp},
                     {"samples", stats.camera_rays},
                     {"rays", stats.rays},
                     {"triangles", scene_->triangle_count},
                     {"refinements", cache_.meshes().refinements() - refinements_before},
                     {"peak_memory_bytes", peak_memory_bytes()},
                     {"texture_lookups", texture_lookups},
                     {"threads", cmd_.threads},
                     {"time", utc_now()}});
      stats_->append(record);
      const std::string tex = texture_lookups ? fmt::format(", {:.2f} M texture lookups/s",
                                                            double(texture_lookups) / std::max(stats.seconds, 1e-9) * 1e-6)
                                              : "";
      progress.finish(fmt::format("done in {} (build {}, render {}): {:.2f} Mrays/s{}, wrote {}{}",
                                  format_duration(total_s), format_duration(build_s), format_duration(stats.seconds),
                                  double(stats.rays) / std::max(stats.seconds, 1e-9) * 1e-6, tex, ff.exr,
                                  ff.png.empty() ? "" : " and " + ff.png));
    } catch (...) {
      progress.abandon();
      throw;
    }
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    const bool bad_input = dynamic_cast<const Error*>(&e) != nullptr;
    // The first frame's scene completes the preflight: what only the built geometry shows
    // (an object beyond the traced coordinates, a profile too short for float probes) stops
    // the run before anything is written, as the shot's other errors do.
    if (bad_input && building && clock.done == 0 && rendered_ == 0) throw;
    std::string what = dynamic_cast<const std::bad_alloc*>(&e) ? "out of memory" : e.what();
    failures_.push_back({f, what, bad_input});
    std::fprintf(stderr, "dermis: frame %d failed: %s\n", f, what.c_str());
    record.update({{"status", "failed"}, {"error", what}, {"seconds", since(t0)}, {"time", utc_now()}});
    stats_->append(record);
    if (animated_) scene_.reset();
  }
  clock.done_seconds += since(t0);
  ++clock.done;
}

void Batch::contact_sheet() {
  if (plan_.frames.size() < 2 || !cmd_.contact_sheet) return;
  std::vector<SheetFrame> cells;
  std::error_code ec;
  for (const FrameFiles& ff : plan_.frames) {
    const std::string& src = ff.png.empty() ? ff.exr : ff.png;
    cells.push_back({ff.frame, fs::is_regular_file(src, ec) ? src : ""});
  }
  SheetOptions so;
  so.title = (fs::path(shot_.path).parent_path().filename() / fs::path(shot_.path).filename()).string() + "  frames " +
             format_frame_list(frames_) + "  " + std::to_string(shot_.render.width) + "x" +
             std::to_string(shot_.render.height) + "  " + std::to_string(shot_.render.spp) + " spp";
  try {
    SheetResult r = write_contact_sheet(plan_.contact_sheet, cells, so, &*display_);
    if (!r.warning.empty()) std::fprintf(stderr, "dermis: warning: %s\n", r.warning.c_str());
    if (!cmd_.quiet) std::printf("dermis: wrote contact sheet %s\n", plan_.contact_sheet.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis: warning: no contact sheet: %s\n", e.what());
  }
}

int Batch::summary() {
  const double total = since(start_);
  if (!cmd_.quiet) {
    std::string line = fmt::format("dermis: {} frame{} in {}: {} rendered", plan_.frames.size(),
                                   plan_.frames.size() == 1 ? "" : "s", format_duration(total), rendered_);
    if (skipped_) line += fmt::format(", {} already complete", skipped_);
    if (!failures_.empty()) line += fmt::format(", {} failed", failures_.size());
    if (rendered_)
      line += fmt::format("; per frame {} rendering + {} build and write ({:.1f}% overhead)",
                          format_duration(render_seconds_ / rendered_), format_duration(overhead_seconds_ / rendered_),
                          100.0 * overhead_seconds_ / std::max(render_seconds_, 1e-9));
    std::printf("%s\n", line.c_str());
  }
  if (failures_.empty()) return kExitOk;
  std::vector<int> failed;
  bool all_input = true;
  for (const FrameFailure& f : failures_) failed.push_back(f.frame), all_input = all_input && f.bad_input;
  // why: one failure's message was printed just above; a long run repeats the first one
  // here, where the end of a log shows it.
  if (failures_.size() == 1)
    std::fprintf(stderr, "dermis: %zu of %zu frames failed: %s\n", failures_.size(), plan_.frames.size(),
                 format_frame_list(failed).c_str());
  else
    std::fprintf(stderr, "dermis: %zu of %zu frames failed: %s (first: frame %d: %s)\n", failures_.size(),
                 plan_.frames.size(), format_frame_list(failed).c_str(), failures_[0].frame,
                 failures_[0].message.c_str());
  return all_input ? kExitBadInput : kExitRenderFailure;
}

int Batch::run() {
  // Nothing has been written before this returns.
  PreparedShot p = prepare_shot(cmd_.shot, cmd_.overrides, cmd_.preview, cmd_.max_memory, &cache_);
  shot_ = std::move(p.shot);
  frames_ = std::move(p.frames);
  plan_ = std::move(p.plan);
  display_.emplace(std::move(p.display));
  textures_ = std::move(p.textures);
  materials_ = std::move(p.materials);
  if (TextureStats ts = textures_->stats(); !cmd_.quiet) {
    if (ts.converted > 0)
      std::printf("textures: converted %d of %d files in %.2f s into %s\n", ts.converted, ts.files,
                  ts.convert_seconds, textures_->cache_dir().c_str());
    if (ts.oiio_filtered > 0) {
      std::printf("textures: %d of %d files are filtered by OpenImageIO's TextureSystem, several times slower per "
                  "lookup than tiles Dermis reads itself:\n",
                  ts.oiio_filtered, ts.files);
      for (const std::string& n : ts.oiio_filtered_notes) std::printf("  %s\n", n.c_str());
    }
  }
  animated_ = shot_is_animated(shot_);
  stats_.emplace(plan_.stats);
  remove_stale_temporaries();
  std::vector<size_t> todo = frames_to_render();
  ShotClock clock;
  clock.total = int(todo.size());
  for (size_t k = 0; k < todo.size(); ++k) {
    clock.index = int(k);
    render_one(todo[k], clock);
  }
  contact_sheet();
  return summary();
}

}  // namespace

int run_render(const RenderCommand& cmd) {
  SignalGuard signals;
  try {
    return Batch(cmd).run();
  } catch (const Interrupted& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "dermis: interrupted by %s: removed the current frame's temporaries, kept completed frames\n",
                 signal_name(e.signal()).c_str());
    return exit_status_for(e.signal());
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "dermis: render failed: out of memory\n");
    return kExitRenderFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis: render failed: %s\n", e.what());
    return kExitRenderFailure;
  }
}

}  // namespace dermis
