#include "src/app/preflight.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "geometry/mesh.h"
#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/tessellator.h"
#include "src/io/image_input.h"
#include "src/render/motion.h"
#include "src/render/renderer.h"
#include "src/render/scene_cache.h"

namespace fs = std::filesystem;

namespace dermis {

namespace {

bool ends_with_nocase(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

void add(ErrorList& errors, const ErrorEntry& at, const std::string& message) {
  errors.add(at.file, at.location, message);
}

void add_all(ErrorList& errors, const Error& e) {
  for (const ErrorEntry& x : e.entries()) errors.add(x.file, x.location, x.message);
}

/// Why `path` cannot be read as an input file, or empty. Never opens it (a FIFO would
/// block).
std::string input_file_problem(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::string("cannot open: ") + std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a folder, not a file";
  if (!S_ISREG(st.st_mode))
    return std::string("is not a regular file (") + (S_ISFIFO(st.st_mode) ? "a FIFO" : "a device or socket") + ")";
  if (::access(path.c_str(), R_OK) != 0) return std::string("cannot read: ") + std::strerror(errno);
  return "";
}

/// Why files cannot be created in `dir` (creating the missing folders), or empty. Looks
/// only: nothing is created.
std::string folder_problem(const fs::path& dir) {
  fs::path p = dir.empty() ? fs::path(".") : dir;
  std::error_code ec;
  while (!fs::exists(p, ec)) {
    // why: a relative folder with no parent ("out", from `dermis render shot.json` in the
    // shot's own folder) is made in the working folder.
    if (!p.has_parent_path()) {
      if (p.is_relative()) p = ".";
      break;
    }
    if (p.parent_path() == p) break;
    p = p.parent_path();
  }
  if (!fs::exists(p, ec)) return "cannot create folder " + dir.string();
  if (!fs::is_directory(p, ec))
    return "cannot create folder " + dir.string() + ": " + p.string() + " is a file, not a folder";
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    return "folder " + p.string() + " is not writable: " + std::strerror(errno);
  return "";
}

/// Why an output file cannot be (re)placed at `path`, or empty.
std::string final_name_problem(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0) return "";
  if (S_ISDIR(st.st_mode)) return "a folder is in the way of output file " + path;
  if (!S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode)) return "a special file (FIFO or device) is in the way of " + path;
  return "";
}

/// The output files' common name without the frame field: "out/f.####.exr" -> "out/f".
std::string sequence_base(const std::string& pattern) {
  fs::path p(pattern);
  std::string name = p.filename().string();
  name = name.substr(0, name.size() - 4);  // ".exr"
  std::string out;
  for (size_t i = 0; i < name.size();) {
    if (name[i] != '#') {
      out += name[i++];
      continue;
    }
    // why: drop the separator in front of the frame field with it ("f.####" -> "f").
    if (!out.empty() && (out.back() == '.' || out.back() == '_' || out.back() == '-')) out.pop_back();
    while (i < name.size() && name[i] == '#') ++i;
  }
  if (out.empty() || out == ".") out = "frames";
  std::string dir = p.parent_path().string();
  std::string stripped;  // '#' runs in folder names cannot name one folder: cut them
  for (char c : dir)
    if (c != '#') stripped += c;
  return (fs::path(stripped) / out).string();
}

std::string topology_counts(const Cage& c) {
  return std::to_string(c.positions.size()) + " cage vertices, " + std::to_string(c.face_count()) + " faces";
}

std::string mesh_counts(const TriangleMesh& m) {
  return std::to_string(m.positions.size()) + " vertices, " + std::to_string(m.triangle_count()) + " triangles" +
         (m.corner_normals.empty() ? "" : ", normals") + (m.corner_uvs.empty() ? "" : ", UVs");
}

/// The object-to-world transform at mid-shutter (where adaptive rates are measured).
Transform mid_shutter_transform(const ObjectDesc& o, const FrameMotion& fm) {
  if (o.keys.size() > 1) return AnimatedTransform(o.keys, o.interpolation).evaluate(fm.interval.at(0.5f)).transform();
  return o.object_to_world;
}

/// The triangle estimate of a cage against the budget, as the build would measure it.
void check_budget(const Cage& cage, const ObjectDesc& o, const FrameMotion* fm, uint64_t max_triangles,
                  ErrorList& errors) {
  TessellationOptions options;
  options.max_triangles = max_triangles;
  if (o.subdiv->adaptive() && fm && fm->camera) {
    std::shared_ptr<const Camera> camera = fm->camera;
    Transform xf = mid_shutter_transform(o, *fm);
    options.edge_pixels = [camera, xf](Vec3 a, Vec3 b) {
      Vec2 ra, rb;
      if (!camera->project(xf.point(a), 0.5f, ra) || !camera->project(xf.point(b), 0.5f, rb))
        return std::numeric_limits<float>::infinity();
      Vec2 d = ra - rb;
      return std::sqrt(d.x * d.x + d.y * d.y);
    };
  }
  try {
    // why: above the budget the constructor throws the budget message before dicing, so
    // the preflight reports exactly what the build would.
    if (Tessellator::estimate_triangles(cage, *o.subdiv, options) > max_triangles)
      Tessellator(cage, *o.subdiv, options);
  } catch (const Error& e) {
    add_all(errors, e);
  }
}

/// The frames of a sequence whose shutter interval (at each requested frame) touches them.
std::set<int> sequence_frames_needed(const std::vector<MotionInterval>& intervals) {
  std::set<int> files;
  for (const MotionInterval& iv : intervals) {
    // why: the geometry at time T blends frames floor(T) and floor(T) + 1 (unless T is a
    // whole frame), so the interval's files run from floor(open) to ceil(close).
    int first = int(std::floor(iv.open)), last = int(std::ceil(iv.close));
    for (int f = first; f <= last; ++f) files.insert(f);
  }
  return files;
}

class InputChecker {
 public:
  InputChecker(const Shot& shot, const std::vector<int>& frames, SceneCache* cache, ErrorList& errors)
      : shot_(shot), frames_(frames), cache_(cache), errors_(errors) {}

  void check(const std::vector<RequiredInput>& inputs) {
    for (const RequiredInput& in : inputs) {
      std::string problem = input_file_problem(in.path);
      if (!problem.empty()) {
        std::string what = in.kind == RequiredInput::Kind::Image ? "environment map " : "mesh ";
        if (in.kind == RequiredInput::Kind::CageSequenceFrame || in.kind == RequiredInput::Kind::MeshSequenceFrame)
          what = "frame " + std::to_string(in.sequence_frame) + " of the mesh sequence, ";
        errors_.add(in.shot, in.location, what + in.path + " " + problem);
        continue;
      }
      try {
        check_one(in);
      } catch (const Error& e) {
        add_all(errors_, e);
      }
    }
  }

 private:
  void check_one(const RequiredInput& in) {
    const ObjectDesc* o = in.object >= 0 ? &shot_.objects[size_t(in.object)] : nullptr;
    switch (in.kind) {
      case RequiredInput::Kind::Mesh:
        read_obj(in.path, o->name);
        break;
      case RequiredInput::Kind::MeshSequenceFrame: {
        TriangleMesh m = read_obj(in.path, o->name);
        auto [it, first] = first_mesh_.try_emplace(in.object, in.path, std::move(m));
        if (first) break;
        const TriangleMesh& a = it->second.second;
        bool same = a.positions.size() == m.positions.size() && a.indices == m.indices &&
                    a.corner_normals.size() == m.corner_normals.size() && a.corner_uvs.size() == m.corner_uvs.size();
        if (!same)
          errors_.add(in.path, "",
                      "object '" + o->name + "': mesh sequence changes topology: this frame has " + mesh_counts(m) +
                          " but " + it->second.first + " has " + mesh_counts(a));
        break;
      }
      case RequiredInput::Kind::Cage:
      case RequiredInput::Kind::CageSequenceFrame:
        check_cage(in, *o);
        break;
      case RequiredInput::Kind::Image:
        if (cache_)
          cache_->image(in.path, [](const std::string& p) { return read_image(p); });
        else
          read_image(in.path);
        break;
    }
  }

  void check_cage(const RequiredInput& in, const ObjectDesc& o) {
    Cage cage = read_cage_obj(in.path, o.name);
    auto it = first_cage_.find(in.object);
    if (it != first_cage_.end()) {
      const Cage& a = it->second;
      std::string diff = cage_topology_difference(a, cage);
      if (a.positions.size() != cage.positions.size() || a.face_vertex_counts != cage.face_vertex_counts)
        errors_.add(in.path, "",
                    "object '" + o.name + "': mesh sequence changes topology: this frame has " + topology_counts(cage) +
                        " but " + a.source + " has " + topology_counts(a));
      else if (!diff.empty())
        errors_.add(in.path, "",
                    "object '" + o.name + "': mesh sequence changes topology: " + diff + " from " + a.source +
                        " (every frame must have the first one's faces, UVs and tags)");
      else if (o.subdiv->adaptive())
        budget_at_frames(cage, o);
      return;
    }
    // The first cage of an object: its topology is what every frame refines.
    if (o.subdiv->adaptive())
      budget_at_frames(cage, o);
    else
      check_budget(cage, o, nullptr, shot_.render.max_triangles, errors_);
    first_cage_.emplace(in.object, std::move(cage));
  }

  /// Adaptive rates depend on the frame's camera and pose: estimated at each requested
  /// frame whose mid-shutter pose is this file (every frame for a cage that is not a
  /// sequence).
  void budget_at_frames(const Cage& cage, const ObjectDesc& o) {
    size_t before = errors_.size();
    for (int f : frames_) {
      FrameMotion fm = frame_motion(shot_, f);
      if (o.mesh_sequence && frame_path(o.mesh, int(std::lround(fm.interval.at(0.5f)))) != cage.source) continue;
      check_budget(cage, o, &fm, shot_.render.max_triangles, errors_);
      if (errors_.size() != before) return;  // one report per object
    }
  }

  const Shot& shot_;
  const std::vector<int>& frames_;
  SceneCache* cache_;
  ErrorList& errors_;
  std::map<int, Cage> first_cage_;
  std::map<int, std::pair<std::string, TriangleMesh>> first_mesh_;
};

}  // namespace

std::string normalize_frame_pattern(const std::string& pattern) {
  std::string out;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '%') {
      size_t j = i + 1;
      while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
      if (j < pattern.size() && pattern[j] == 'd') {
        std::string digits = pattern.substr(i + 1, j - i - 1);
        // why: "%04d" pads to 4, "%d" does not pad; '#' runs pad to their length.
        size_t width = digits.empty() ? 1 : std::min<size_t>(std::stoul(digits.substr(0, 3)), 32);
        out.append(std::max<size_t>(width, 1), '#');
        i = j;
        continue;
      }
    }
    out += pattern[i];
  }
  return out;
}

OutputPlan plan_outputs(const std::string& pattern, const std::vector<int>& frames, bool preview,
                        const ErrorEntry& origin) {
  OutputPlan plan;
  plan.pattern = normalize_frame_pattern(pattern);
  const std::string& p = plan.pattern;
  const size_t slash = p.find_last_of('/');
  const std::string name = slash == std::string::npos ? p : p.substr(slash + 1);
  if (name.empty() || name == "." || name == "..")
    throw Error(origin.file, origin.location,
                "output \"" + pattern + "\" names a folder: give a file pattern such as \"" +
                    (p.empty() ? std::string("out/") : p.substr(0, slash + 1)) + "frame.####.exr\"");
  if (!ends_with_nocase(name, ".exr"))
    throw Error(
        origin.file, origin.location,
        "output \"" + pattern + "\" must end in \".exr\" (frames are OpenEXR; PNG previews are written beside them)");
  if (name.size() == 4)
    throw Error(origin.file, origin.location, "output \"" + pattern + "\" has no file name before \".exr\"");
  for (int f : frames) {
    FrameFiles ff;
    ff.frame = f;
    ff.exr = frame_path(p, f);
    if (preview) ff.png = fs::path(ff.exr).replace_extension(".png").string();
    plan.frames.push_back(std::move(ff));
  }
  const std::string base = sequence_base(p);
  plan.stats = base + ".stats.jsonl";
  plan.contact_sheet = base + ".contact.png";
  return plan;
}

std::vector<RequiredInput> required_inputs(const Shot& shot, const std::vector<int>& frames) {
  std::vector<MotionInterval> intervals;
  for (int f : frames) intervals.push_back(frame_motion(shot, f).interval);
  std::vector<RequiredInput> inputs;
  std::set<std::pair<int, std::string>> seen;
  auto push = [&](RequiredInput in) {
    if (seen.insert({int(in.kind), in.path}).second) inputs.push_back(std::move(in));
  };
  for (size_t i = 0; i < shot.objects.size(); ++i) {
    const ObjectDesc& o = shot.objects[i];
    RequiredInput in;
    in.shot = shot.path;
    in.location = o.location + "/mesh";
    in.object = int(i);
    if (o.mesh_sequence) {
      in.kind = o.subdiv ? RequiredInput::Kind::CageSequenceFrame : RequiredInput::Kind::MeshSequenceFrame;
      for (int f : sequence_frames_needed(intervals)) {
        in.path = frame_path(o.mesh, f);
        in.sequence_frame = f;
        push(in);
      }
    } else {
      in.kind = o.subdiv ? RequiredInput::Kind::Cage : RequiredInput::Kind::Mesh;
      in.path = o.mesh;
      push(in);
    }
  }
  for (const LightDesc& l : shot.lights) {
    if (l.type != LightType::Environment || l.map.empty()) continue;
    RequiredInput in;
    in.kind = RequiredInput::Kind::Image;
    in.shot = shot.path;
    in.location = l.location + "/map";
    in.path = l.map;
    push(in);
  }
  return inputs;
}

uint64_t frame_buffer_bytes(int width, int height, int channels) {
  // Per pixel: the film (4 bytes a channel); then either the EXR's float storage copy plus
  // OpenEXR's half conversion (6 a channel), or the display path's float RGBA copy, its
  // 8-bit image and the saved alpha (24).
  const uint64_t per_pixel = 4ull * uint64_t(channels) + std::max<uint64_t>(6ull * uint64_t(channels), 24);
  return uint64_t(width) * uint64_t(height) * per_pixel;
}

uint64_t default_memory_budget(std::string& origin) {
  uint64_t phys = uint64_t(::sysconf(_SC_PHYS_PAGES)) * uint64_t(::sysconf(_SC_PAGESIZE));
  origin = "half of this machine's " + format_bytes(phys);
  // A cgroup limit (v2, then v1) below the physical memory is the real ceiling.
  for (const char* f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    uint64_t limit = 0;
    if (in >> limit && limit > 0 && limit < phys) {
      phys = limit;
      origin = "half of this process's memory limit of " + format_bytes(phys) + " (" + f + ")";
    }
  }
  return phys / 2;
}

std::string format_bytes(uint64_t b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = double(b);
  int u = 0;
  while (v >= 1024 && u < 5) v /= 1024, ++u;
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

OutputPlan preflight(const Shot& shot, const PreflightOptions& opt, SceneCache* cache) {
  ErrorList errors;
  OutputPlan plan;
  try {
    plan = plan_outputs(shot.render.output, opt.frames, opt.preview, opt.output_origin);
  } catch (const Error& e) {
    add_all(errors, e);
  }
  // Output folders and final names, each problem once.
  std::set<std::string> folders, reported;
  size_t name_problems = 0;
  auto check_name = [&](const std::string& path) {
    if (path.empty()) return;
    folders.insert(fs::path(path).parent_path().string());
    std::string problem = final_name_problem(path);
    if (problem.empty()) return;
    // why: one pattern gives the same problem for every frame; five examples suffice.
    if (++name_problems <= 5) add(errors, opt.output_origin, problem);
  };
  for (const FrameFiles& f : plan.frames) {
    check_name(f.exr);
    check_name(f.png);
  }
  if (!plan.frames.empty()) {
    check_name(plan.stats);
    if (plan.frames.size() > 1) check_name(plan.contact_sheet);
  }
  if (name_problems > 5)
    add(errors, opt.output_origin, "... and " + std::to_string(name_problems - 5) + " more files in the way");
  for (const std::string& d : folders) {
    std::string problem = folder_problem(d);
    if (!problem.empty() && reported.insert(problem).second) add(errors, opt.output_origin, problem);
  }

  // Frame buffers against the memory budget, before anything is allocated.
  const RenderSettings& rs = shot.render;
  const int channels = int(frame_channels(rs.aovs).size());
  const uint64_t need = frame_buffer_bytes(rs.width, rs.height, channels);
  if (opt.memory_budget > 0 && need > opt.memory_budget)
    add(errors, opt.resolution_origin,
        "a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) + " frame with " + std::to_string(channels) +
            " channels needs an estimated " + format_bytes(need) + " of frame buffers, above the budget of " +
            format_bytes(opt.memory_budget) + " (" + opt.budget_origin +
            "); lower the resolution or raise --max-memory");

  InputChecker(shot, opt.frames, cache, errors).check(required_inputs(shot, opt.frames));
  errors.throw_if_any();
  return plan;
}

}  // namespace dermis
