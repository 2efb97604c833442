#pragma once
/// Triangle meshes as the renderer traces them: world-space positions, one shared index
/// buffer, and per-corner shading normals and UVs (face-varying data cannot be Embree
/// vertex attributes, so it is indexed by primitive: corner k of triangle p is 3p+k).

#include <cstdint>
#include <string>
#include <vector>

#include "src/core/transform.h"
#include "src/core/vec.h"

namespace dermis {

struct TriangleMesh {
  std::string name;
  std::vector<Vec3> positions;
  std::vector<uint32_t> indices;     ///< 3 per triangle
  std::vector<Vec3> corner_normals;  ///< 3 per triangle, or empty (faceted)
  std::vector<Vec2> corner_uvs;      ///< 3 per triangle, or empty
  /// Deformation blur: positions (and corner normals, when present) at motion time steps
  /// 1..N-1, evenly spaced over the shutter; `positions` is step 0. Same indices.
  std::vector<std::vector<Vec3>> motion_positions;
  std::vector<std::vector<Vec3>> motion_corner_normals;
  size_t time_steps() const { return 1 + motion_positions.size(); }
  /// Positions of step k (0 = `positions`).
  const std::vector<Vec3>& step_positions(size_t k) const { return k == 0 ? positions : motion_positions[k - 1]; }
  size_t triangle_count() const { return indices.size() / 3; }
  /// Apply a transform to positions and normals in place.
  void transform(const Transform& xf);
  /// Apply one transform per time step (`xf.size()` must equal time_steps(), or the
  /// mesh is static and becomes deforming with xf.size() steps).
  void transform_steps(const std::vector<Transform>& xf);
};

/// Read an OBJ file with the strict reader of obj_file.h and fan-triangulate its faces
/// from their first corner (n-gons should be convex); fan triangles that repeat a vertex
/// are left out (they have no area). Corner UVs and normals come from the faces' `vt` and
/// `vn` indices (all faces have them, or none); a corner whose `vn` is zero takes its
/// triangle's geometric normal. Throws dermis::Error for everything read_obj_file refuses
/// (each entry at file:line:col, prefixed "object 'name': ") and for a mesh of which no
/// triangle is left.
TriangleMesh read_obj(const std::string& path, const std::string& name);

}  // namespace dermis
