#include "src/render/motion.h"

#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"
#include "src/render/scene_cache.h"

namespace dermis {

FrameMotion frame_motion(const Shot& shot, int frame) {
  FrameMotion fm;
  float f = float(frame);
  const CameraDesc& c = shot.camera;
  if (c.has_motion()) {
    fm.interval = {f + c.shutter_open, f + c.shutter_close};
    fm.blur = true;
  } else {
    bool mv = std::find(shot.render.aovs.begin(), shot.render.aovs.end(), "motion") != shot.render.aovs.end();
    fm.interval = mv ? MotionInterval{f - 0.5f, f + 0.5f} : MotionInterval{f, f};
  }
  fm.camera = std::make_shared<const Camera>(c, shot.render.width, shot.render.height, fm.interval, fm.blur);
  fm.max_triangles = shot.render.max_triangles;
  fm.camera_animated = c.keys.size() > 1;
  return fm;
}

struct MeshCache::TessEntry {
  std::unique_ptr<Tessellator> tessellator;
  Cage topology;  // the cage it was built from
  SubdivSettings settings;
  uint64_t max_triangles = 0;
  bool reusable = false;
  std::optional<TriangleMesh> rest;
  uint64_t used = 0;
};

MeshCache::MeshCache() = default;
MeshCache::~MeshCache() = default;

template <class Map>
void MeshCache::evict(Map& m) {
  for (auto it = m.begin(); it != m.end();) {
    if (it->second.used + 1 < build_)
      it = m.erase(it);
    else
      ++it;
  }
}

void MeshCache::start_build() {
  ++build_;
  // why: keep what the previous build used (the next frame of a sequence shares files with
  // it, a static mesh is used by every frame) and drop the rest, so that a long sequence
  // does not accumulate every frame's cage in memory.
  evict(meshes_);
  evict(cages_);
  evict(cage_positions_);
  for (auto it = tessellators_.begin(); it != tessellators_.end();) {
    if (it->second->used + 1 < build_)
      it = tessellators_.erase(it);
    else
      ++it;
  }
}

const TriangleMesh& MeshCache::get(const std::string& path, const std::string& name) {
  auto it = meshes_.find(path);
  if (it == meshes_.end()) {
    it = meshes_.emplace(path, Entry<TriangleMesh>{read_obj(path, name)}).first;
    ++files_read_;
  }
  it->second.used = build_;
  return it->second.value;
}

const Cage& MeshCache::cage(const std::string& path, const std::string& name) {
  auto it = cages_.find(path);
  if (it == cages_.end()) {
    it = cages_.emplace(path, Entry<Cage>{read_cage_obj(path, name)}).first;
    ++files_read_;
  }
  it->second.used = build_;
  return it->second.value;
}

const std::vector<Vec3>& MeshCache::cage_positions(const std::string& path, const std::string& name) {
  auto it = cage_positions_.find(path);
  if (it == cage_positions_.end()) {
    try {
      it = cage_positions_.emplace(path, Entry<std::vector<Vec3>>{read_cage_positions(path)}).first;
      ++files_read_;
    } catch (const Error& e) {
      // why: the pose reader does not know the object; every other cage error names it.
      std::vector<ErrorEntry> entries = e.entries();
      for (ErrorEntry& entry : entries) entry.message = "object '" + name + "': " + entry.message;
      throw Error(std::move(entries));
    }
  }
  it->second.used = build_;
  return it->second.value;
}

const Tessellator& MeshCache::tessellator(const std::string& key, const Cage& cage, const SubdivSettings& settings,
                                          const TessellationOptions& options, bool reusable) {
  auto same_settings = [](const SubdivSettings& a, const SubdivSettings& b) {
    return a.scheme == b.scheme && a.level == b.level && a.max_edge_pixels == b.max_edge_pixels &&
           a.max_level == b.max_level && a.boundary == b.boundary && a.face_varying == b.face_varying &&
           a.crease_method == b.crease_method && a.smooth_triangles == b.smooth_triangles;
  };
  std::unique_ptr<TessEntry>& e = tessellators_[key];
  if (!(e && e->reusable && reusable && same_settings(e->settings, settings) &&
        e->max_triangles == options.max_triangles && cage_topology_difference(e->topology, cage).empty())) {
    auto fresh = std::make_unique<TessEntry>();
    fresh->tessellator = std::make_unique<Tessellator>(cage, settings, options);
    fresh->topology = cage;
    fresh->settings = settings;
    fresh->max_triangles = options.max_triangles;
    fresh->reusable = reusable;
    e = std::move(fresh);
    ++refinements_;
  }
  e->used = build_;
  return *e->tessellator;
}

const TriangleMesh& MeshCache::rest_mesh(const std::string& key) {
  TessEntry& e = *tessellators_.at(key);
  if (!e.rest) e.rest = e.tessellator->evaluate();
  return *e.rest;
}

namespace {

std::string counts(const TriangleMesh& m) {
  return std::to_string(m.positions.size()) + " vertices, " + std::to_string(m.triangle_count()) + " triangles" +
         (m.corner_normals.empty() ? "" : ", normals") + (m.corner_uvs.empty() ? "" : ", UVs");
}

/// A sequence's frames must share their topology exactly.
void check_same_topology(const TriangleMesh& a, const std::string& fa, const TriangleMesh& b, const std::string& fb) {
  bool same = a.positions.size() == b.positions.size() && a.indices == b.indices &&
              a.corner_normals.size() == b.corner_normals.size() && a.corner_uvs.size() == b.corner_uvs.size();
  if (!same)
    throw Error(fb, "",
                "mesh sequence changes topology: this frame has " + counts(b) + " but " + fa + " has " + counts(a));
}

/// The sequence's mesh at absolute time T (frames): the two bracketing frames blended.
TriangleMesh sequence_at(const ObjectDesc& o, float T, MeshCache& cache) {
  int a = int(std::floor(T));
  float w = T - float(a);
  std::string fa = frame_path(o.mesh, a);
  TriangleMesh m = cache.get(fa, o.name);
  if (w <= 0) return m;
  std::string fb = frame_path(o.mesh, a + 1);
  const TriangleMesh& b = cache.get(fb, o.name);
  check_same_topology(m, fa, b, fb);
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = lerp(w, m.positions[i], b.positions[i]);
  for (size_t i = 0; i < m.corner_normals.size(); ++i)
    m.corner_normals[i] = normalize(lerp(w, m.corner_normals[i], b.corner_normals[i]));
  return m;
}

/// Cage positions of a subdivided sequence at absolute time T (frames): the two bracketing
/// frames blended. `first` is the file the topology came from; every frame must have as
/// many vertices.
std::vector<Vec3> cage_sequence_at(const ObjectDesc& o, float T, const std::string& first, MeshCache& cache) {
  const Cage& topology = cache.cage(first, o.name);
  auto frame = [&](int f) -> const std::vector<Vec3>& {
    std::string path = frame_path(o.mesh, f);
    if (path == first) return topology.positions;
    const std::vector<Vec3>& p = cache.cage_positions(path, o.name);
    if (p.size() != topology.positions.size())
      throw Error(path, "",
                  "object '" + o.name + "': mesh sequence changes topology: this frame has " +
                      std::to_string(p.size()) + " cage vertices but " + first + " has " +
                      std::to_string(topology.positions.size()));
    return p;
  };
  int a = int(std::floor(T));
  float w = T - float(a);
  std::vector<Vec3> pose = frame(a);
  if (w <= 0) return pose;
  const std::vector<Vec3>& b = frame(a + 1);
  for (size_t i = 0; i < pose.size(); ++i) pose[i] = lerp(w, pose[i], b[i]);
  return pose;
}

/// Pixels between the raster projections of an object-space edge at mid-shutter; an end
/// behind the camera makes the edge count as infinitely long (diced at max_level).
EdgePixelsFn projected_edge(std::shared_ptr<const Camera> camera, Transform object_to_world) {
  return [camera = std::move(camera), xf = object_to_world](Vec3 a, Vec3 b) {
    Vec2 ra, rb;
    if (!camera->project(xf.point(a), 0.5f, ra) || !camera->project(xf.point(b), 0.5f, rb))
      return std::numeric_limits<float>::infinity();
    Vec2 d = ra - rb;
    return std::sqrt(d.x * d.x + d.y * d.y);
  };
}

/// A subdivided object in object space: the cage refined and diced once, then its limit
/// surface evaluated at every step time (one shared index buffer and UV set).
/// `dicing_xf` is the object-to-world at mid-shutter, where adaptive rates are measured.
TriangleMesh subdivided_mesh(const ObjectDesc& o, const std::vector<float>& times, const Transform& dicing_xf,
                             const FrameMotion& fm, MeshCache& cache) {
  std::string first = o.mesh_sequence ? frame_path(o.mesh, int(std::floor(times[0]))) : o.mesh;
  const Cage& topology = cache.cage(first, o.name);
  std::vector<std::vector<Vec3>> poses;
  if (o.mesh_sequence)
    for (float t : times) poses.push_back(cage_sequence_at(o, t, first, cache));
  else
    poses.push_back(topology.positions);

  TessellationOptions options;
  options.max_triangles = fm.max_triangles;
  std::optional<Cage> posed;  // the cage at mid-shutter, to measure adaptive rates on
  if (o.subdiv->adaptive() && fm.camera) {
    options.edge_pixels = projected_edge(fm.camera, dicing_xf);
    if (o.mesh_sequence) {
      posed = topology;
      posed->positions = cage_sequence_at(o, fm.interval.at(0.5f), first, cache);
    }
  }
  // The refined topology is reused across frames unless the dicing depends on the frame:
  // adaptive rates measured on a moving object or through a moving camera.
  const bool reusable = !o.subdiv->adaptive() || (!o.mesh_sequence && o.keys.size() <= 1 && !fm.camera_animated);
  const std::string key = o.location + "|" + o.name + "|" + o.mesh;
  const Tessellator& tessellator = cache.tessellator(key, posed ? *posed : topology, *o.subdiv, options, reusable);
  if (!o.mesh_sequence) return cache.rest_mesh(key);  // no deformation: one limit mesh for every frame
  TriangleMesh mesh = tessellator.evaluate(poses[0]);
  for (size_t k = 1; k < poses.size(); ++k) {
    mesh.motion_positions.emplace_back();
    mesh.motion_corner_normals.emplace_back();
    tessellator.evaluate_step(poses[k], mesh.motion_positions.back(), mesh.motion_corner_normals.back());
  }
  return mesh;
}

}  // namespace

uint32_t add_object(Accel& accel, const ObjectDesc& o, const FrameMotion& fm, MeshCache& cache) {
  bool keyed = o.keys.size() > 1;
  bool moves = (keyed || o.mesh_sequence) && fm.interval.length() > 0;
  int n = 1;
  if (moves) {
    n = o.motion_samples;
    if (!fm.blur && n % 2 == 0) ++n;  // motion vectors only: the centre step is the frame
  }
  std::vector<float> times(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    times[size_t(k)] = n == 1 ? fm.interval.at(0.5f) : fm.interval.at(float(k) / float(n - 1));

  // Geometry in object space at each step.
  TriangleMesh mesh;
  if (o.subdiv) {
    Transform mid = keyed ? AnimatedTransform(o.keys, o.interpolation).evaluate(fm.interval.at(0.5f)).transform()
                          : o.object_to_world;
    mesh = subdivided_mesh(o, times, mid, fm, cache);
  } else if (o.mesh_sequence) {
    mesh = sequence_at(o, times[0], cache);
    if (n > 1) {
      std::string first = frame_path(o.mesh, int(std::floor(times[0])));
      for (int k = 1; k < n; ++k) {
        TriangleMesh s = sequence_at(o, times[size_t(k)], cache);
        check_same_topology(mesh, first, s, frame_path(o.mesh, int(std::floor(times[size_t(k)]))));
        mesh.motion_positions.push_back(std::move(s.positions));
        if (!mesh.corner_normals.empty()) mesh.motion_corner_normals.push_back(std::move(s.corner_normals));
      }
    }
  } else {
    mesh = cache.get(o.mesh, o.name);
  }
  mesh.name = o.name;

  if (keyed && n > 1) {
    AnimatedTransform anim(o.keys, o.interpolation);
    std::vector<Trs> steps;
    for (float t : times) steps.push_back(anim.evaluate(t));
    return accel.add_instance(std::move(mesh), std::move(steps));
  }
  Transform xf = keyed ? AnimatedTransform(o.keys, o.interpolation).evaluate(times[0]).transform() : o.object_to_world;
  mesh.transform(xf);
  return accel.add(std::move(mesh));
}

}  // namespace dermis
