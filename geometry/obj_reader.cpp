// Plain meshes: the shared strict OBJ reader (obj_file.h), fan-triangulated.
#include "geometry/mesh.h"
#include "geometry/obj_file.h"
#include "src/core/error.h"

namespace dermis {

void TriangleMesh::transform(const Transform& xf) {
  for (auto& p : positions) p = xf.point(p);
  for (auto& n : corner_normals) n = normalize(xf.normal(n));
  for (auto& step : motion_positions)
    for (auto& p : step) p = xf.point(p);
  for (auto& step : motion_corner_normals)
    for (auto& n : step) n = normalize(xf.normal(n));
}

void TriangleMesh::transform_steps(const std::vector<Transform>& xf) {
  if (xf.empty()) return;
  if (motion_positions.empty() && xf.size() > 1) {
    motion_positions.assign(xf.size() - 1, positions);
    if (!corner_normals.empty()) motion_corner_normals.assign(xf.size() - 1, corner_normals);
  }
  for (size_t k = 0; k < time_steps() && k < xf.size(); ++k) {
    auto& ps = k == 0 ? positions : motion_positions[k - 1];
    for (auto& p : ps) p = xf[k].point(p);
    if (corner_normals.empty()) continue;
    auto& ns = k == 0 ? corner_normals : motion_corner_normals[k - 1];
    for (auto& n : ns) n = normalize(xf[k].normal(n));
  }
}

TriangleMesh read_obj(const std::string& path, const std::string& name) {
  ObjFile obj = read_obj_file(path, "object '" + name + "': ");
  TriangleMesh mesh;
  mesh.name = name;
  mesh.positions = std::move(obj.positions);
  const bool has_uvs = !obj.uv_indices.empty(), has_normals = !obj.normal_indices.empty();
  size_t offset = 0;
  for (size_t f = 0; f < obj.face_count(); offset += obj.face_sizes[f], ++f) {
    const uint32_t* v = obj.position_indices.data() + offset;
    // Fan from corner 0 (faces should be convex); a triangle that repeats a vertex has no
    // area and is left out.
    for (uint32_t k = 1; k + 1 < obj.face_sizes[f]; ++k) {
      const size_t c[3] = {offset, offset + k, offset + k + 1};
      if (v[0] == v[k] || v[k] == v[k + 1] || v[0] == v[k + 1]) continue;
      for (size_t ci : c) mesh.indices.push_back(obj.position_indices[ci]);
      if (has_uvs)
        for (size_t ci : c) mesh.corner_uvs.push_back(obj.uvs[obj.uv_indices[ci]]);
      if (!has_normals) continue;
      // why: a zero `vn` has no direction; its corner takes the triangle's own normal.
      Vec3 p0 = mesh.positions[v[0]], p1 = mesh.positions[v[k]], p2 = mesh.positions[v[k + 1]];
      Vec3 ng = cross(p1 - p0, p2 - p0);
      ng = length_squared(ng) > 0 ? normalize(ng) : Vec3(0, 0, 1);
      for (size_t ci : c) {
        Vec3 n = obj.normals[obj.normal_indices[ci]];
        mesh.corner_normals.push_back(length_squared(n) > 0 ? normalize(n) : ng);
      }
    }
  }
  if (mesh.indices.empty())
    throw Error(path, "", "object '" + name + "': every face repeats a vertex: the mesh has no area to render");
  return mesh;
}

}  // namespace dermis
