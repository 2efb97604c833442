#pragma once
/// Subdivision cages: the control mesh of a subdivision surface with its OpenSubdiv tags
/// (creases, corners, holes, boundary rules), as read from an OBJ file.
///
/// Tag syntax follows OpenSubdiv's regression shapes and RenderMan's `t` records:
/// `t name nints/nfloats/nstrings ints... floats... strings...`, vertex and face indices
/// 0-based. Sources: OpenSubdiv `regression/common/far_utils.h` (tag meanings); the OBJ
/// records are read by geometry/obj_file.h.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/subdiv/subdiv_settings.h"
#include "src/core/vec.h"

namespace dermis {

/// A sharp or semi-sharp edge between two cage vertices.
struct Crease {
  uint32_t v0 = 0, v1 = 0;
  float sharpness = 0;  ///< 0 smooth .. 10 (or more, or +inf) infinitely sharp
  int line = 0;         ///< source line of the tag (0 when built in code)
};

/// A sharp or semi-sharp vertex.
struct Corner {
  uint32_t vertex = 0;
  float sharpness = 0;
  int line = 0;
};

/// A face removed from the surface (its neighbours still see it as topology).
struct Hole {
  uint32_t face = 0;
  int line = 0;
};

/// The control mesh. Faces are n-gons (n >= 3) listed by vertex count and a flat index
/// array; UVs are face-varying (one uv index per face-vertex, so seams are explicit).
struct Cage {
  std::string name;    ///< object name, used in every error message
  std::string source;  ///< file it came from (empty when built in code)
  std::vector<Vec3> positions;
  std::vector<uint32_t> face_vertex_counts;
  std::vector<uint32_t> face_vertex_indices;
  std::vector<Vec2> uvs;             ///< empty, or the uv values
  std::vector<uint32_t> uv_indices;  ///< empty, or one per face-vertex
  std::vector<Crease> creases;
  std::vector<Corner> corners;
  std::vector<Hole> holes;
  /// Tag settings (`t interpolateboundary`, `t facevaryingboundary`, `t creasemethod`,
  /// `t smoothtriangles`); unset unless the file has the tag. SubdivSettings override them.
  std::optional<BoundaryInterpolation> interpolate_boundary;
  std::optional<FaceVaryingInterpolation> face_varying_boundary;
  std::optional<CreaseMethod> crease_method;
  std::optional<bool> smooth_triangles;
  /// Source line of each face (filled by the reader, empty when built in code).
  std::vector<int> face_lines;

  size_t face_count() const { return face_vertex_counts.size(); }
};

/// Read a cage from an OBJ file with the strict reader of geometry/obj_file.h (`v`, `vt`,
/// n-gon `f` with any index form; `vn` records are checked but unused: normals come from
/// the limit surface; all `o`/`g` groups form one cage, faces numbered in file order) and
/// apply its `t` tags. Throws dermis::Error naming the file, the line (and column for
/// records) and the object for everything read_obj_file refuses, malformed or unknown
/// tags, hierarchical edits (`vertexedit`, `edgeedit`, `faceedit`: OpenSubdiv 3 has none),
/// and the cage errors of check_cage (tags naming vertices, edges or faces that do not exist).
Cage read_cage_obj(const std::string& path, const std::string& name);

/// Only the `v` records of an OBJ file, in order: one pose of a mesh sequence whose
/// topology comes from read_cage_obj (other records are skipped unread). Throws
/// dermis::Error as read_cage_obj does for bad coordinates, a file without `v` records or
/// a missing or special file.
std::vector<Vec3> read_cage_positions(const std::string& path);

}  // namespace dermis
