#pragma once
/// Internal to geometry/subdiv: the limit surface of a cage through OpenSubdiv, built once
/// (topology refined adaptively, patch table, patch map, stencils) and evaluated at fixed
/// (ptex, u, v) sites for any number of cage poses. No OpenSubdiv type appears here.

#include <cstdint>
#include <memory>
#include <vector>

#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/dicing.h"
#include "src/core/vec.h"

namespace dermis {

/// Resolved Sdc options (settings over tags over defaults).
struct LimitOptions {
  SubdivScheme scheme = SubdivScheme::catmull_clark;  ///< not `none`
  BoundaryInterpolation boundary = BoundaryInterpolation::edge_and_corner;
  FaceVaryingInterpolation face_varying = FaceVaryingInterpolation::corners_plus1;
  CreaseMethod crease_method = CreaseMethod::uniform;
  bool smooth_triangles = false;
};

class LimitSurface {
 public:
  /// Builds the topology refiner, refines it adaptively, and builds the patch table,
  /// patch map and stencils. OpenSubdiv's error and warning callbacks are registered once
  /// per process; anything they report here throws dermis::Error naming the object.
  LimitSurface(const Cage& cage, const LimitOptions& options);
  ~LimitSurface();
  LimitSurface(const LimitSurface&) = delete;
  LimitSurface& operator=(const LimitSurface&) = delete;

  /// Whether a patch covers (u,v) of a ptex face (false for holes and, with boundary
  /// interpolation `none`, for faces along open boundaries).
  bool has_patch(uint32_t ptex, float u, float v) const;
  /// First ptex face of a cage face, as OpenSubdiv numbers them (Far::PtexIndices).
  uint32_t first_ptex(uint32_t face) const;

  /// Locate each site's sub-patch once; every site must satisfy has_patch.
  void bind(const std::vector<LimitSite>& sites);
  size_t site_count() const;

  /// Limit positions and unit limit normals (cross of the limit derivatives, in the
  /// winding's direction) at every bound site, for one pose of the cage's vertices.
  void evaluate(const std::vector<Vec3>& cage_positions, std::vector<Vec3>& p, std::vector<Vec3>& n) const;
  /// Face-varying limit UVs at every bound site (empty if the cage has none).
  void evaluate_uvs(std::vector<Vec2>& uv) const;

  /// Per cage vertex, 1 if OpenSubdiv made it an infinitely sharp corner (tagged, pinned by
  /// the boundary rule, or sharpened for being non-manifold): its limit is its position.
  std::vector<uint8_t> corner_vertices() const;
  /// OpenSubdiv's base-level edge of each face-vertex (corner k to k+1), as the cage's
  /// face-vertex order lists them; for checking CageEdges against it.
  std::vector<uint32_t> base_face_edges() const;

  int isolation_level() const;
  /// Control points per pose: cage vertices + refined + patch-local points.
  size_t control_points() const;
  /// Bytes held by the refiner's stencils, the patch table's points and the bound sites.
  size_t bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dermis
