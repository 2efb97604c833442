#include "src/render/scene_cache.h"

#include <tuple>

namespace dermis {

SceneCache::SceneCache() : meshes_(std::make_unique<MeshCache>()) {}
SceneCache::~SceneCache() = default;

const Image& SceneCache::image(const std::string& path, const std::function<Image(const std::string&)>& load) {
  auto it = images_.find(path);
  if (it == images_.end()) {
    it = images_.emplace(path, load(path)).first;
    ++images_loaded_;
  }
  return it->second;
}

std::string cage_topology_difference(const Cage& a, const Cage& b) {
  if (a.positions.size() != b.positions.size()) return "the vertex count differs";
  if (a.face_vertex_counts != b.face_vertex_counts) return "the face count or face sizes differ";
  if (a.face_vertex_indices != b.face_vertex_indices) return "the faces connect different vertices";
  if (a.uv_indices != b.uv_indices || a.uvs.size() != b.uvs.size()) return "the UV layout differs";
  for (size_t i = 0; i < a.uvs.size(); ++i)
    if (!(a.uvs[i].x == b.uvs[i].x && a.uvs[i].y == b.uvs[i].y))
      return "the UV values differ (first at uv " + std::to_string(i) + ")";
  auto crease = [](const Crease& c) { return std::make_tuple(c.v0, c.v1, c.sharpness); };
  bool same = a.creases.size() == b.creases.size();
  for (size_t i = 0; same && i < a.creases.size(); ++i) same = crease(a.creases[i]) == crease(b.creases[i]);
  if (!same) return "the crease tags differ";
  same = a.corners.size() == b.corners.size();
  for (size_t i = 0; same && i < a.corners.size(); ++i)
    same = a.corners[i].vertex == b.corners[i].vertex && a.corners[i].sharpness == b.corners[i].sharpness;
  if (!same) return "the corner tags differ";
  same = a.holes.size() == b.holes.size();
  for (size_t i = 0; same && i < a.holes.size(); ++i) same = a.holes[i].face == b.holes[i].face;
  if (!same) return "the hole tags differ";
  if (a.interpolate_boundary != b.interpolate_boundary || a.face_varying_boundary != b.face_varying_boundary ||
      a.crease_method != b.crease_method || a.smooth_triangles != b.smooth_triangles)
    return "the boundary or crease-method tags differ";
  return "";
}

}  // namespace dermis
