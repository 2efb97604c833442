#pragma once
/// Ray intersection over triangle meshes with motion blur. Embree is an implementation
/// detail of geometry/: no Embree type appears in this header.
///
/// Three kinds of object: static meshes (world space), deforming meshes (one position
/// set per motion time step over one index buffer; Embree interpolates linearly between
/// steps), and rigidly moving meshes (object space, instanced with one TRS per time step
/// through rtcSetGeometryTransformQuaternion: rotation is slerped, so a spinning object
/// keeps its size). Time steps are evenly spaced over ray time [0,1].

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "geometry/mesh.h"
#include "src/core/animation.h"
#include "src/core/ray.h"

namespace dermis {

/// A ray-surface hit: Embree's barycentrics (u weights corner 1, v corner 2).
struct Hit {
  float t = 0;
  float u = 0, v = 0;
  uint32_t mesh = 0;  ///< object id returned by Accel::add / add_instance
  uint32_t prim = 0;  ///< triangle index in that mesh
};

/// Surface data at a hit, in world space, at the ray's time.
struct SurfacePoint {
  Vec3 p;
  Vec3 ng;  ///< unit geometric normal (winding order, flipped to the shading normal's side)
  Vec3 ns;  ///< unit shading normal (interpolated, or ng)
  /// dp/du and dp/dv of the triangle's UV parametrisation (world units per UV unit) when
  /// the mesh has UVs that are not degenerate on the triangle; otherwise dpdu is the first
  /// edge and dpdv = ng x dpdu (a stable tangent frame) and has_uv_derivatives is false.
  Vec3 dpdu, dpdv;
  Vec2 uv;
  bool has_uv_derivatives = false;
};

/// A triangle of a subsurface set at one time: its object and primitive and its corners in
/// world space at that time (Accel::set_triangles_near).
struct SetTriangle {
  uint32_t object = 0;
  uint32_t prim = 0;
  Vec3 p[3];
  float distance = 0;  ///< from the query's centre to the triangle's nearest point
};

/// The point of triangle (a, b, c) nearest to p (a degenerate triangle is treated as its
/// three edges).
Vec3 closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c);

/// One traced ray, for replaying a render's rays elsewhere (the ray-rate benchmark).
struct RayRecord {
  Ray ray;
  bool shadow = false;
};

class Accel {
 public:
  Accel();
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  /// A static or deforming mesh in world space; returns its object id (0, 1, ...).
  uint32_t add(TriangleMesh mesh);
  /// A mesh in object space moving rigidly: `steps` holds its object-to-world TRS at each
  /// time step (at least 2). The mesh may also deform (then its step count must match).
  uint32_t add_instance(TriangleMesh mesh, std::vector<Trs> steps);
  /// Put an object into subsurface set `set` (before commit()): probes of that set hit
  /// only the set's objects. An object belongs to at most one set.
  void set_probe_set(uint32_t object, uint32_t set);
  /// Build the BVH (and one probe scene per subsurface set, ROBUST so that probes through
  /// vertices and edges keep their hits). Throws RenderFailure on an Embree error.
  void commit();
  /// Every surface of subsurface set `set` crossed by `segment` between tmin and tmax at
  /// its time, sorted by distance (then object and primitive, for determinism), with the
  /// duplicates of a crossing reported on two triangles of a shared edge removed.
  void probe(uint32_t set, const Ray& segment, std::vector<Hit>& hits) const;
  /// Every triangle of subsurface set `set` that comes within `radius` of `center` at time
  /// `time` (its closest point at most `radius` away), with its world-space corners at that
  /// time, sorted by object and primitive (for determinism). Found by an Embree point query
  /// on the set's probe scene at that time (rigid instances included), each candidate
  /// then tested exactly. `out` is cleared first.
  void set_triangles_near(uint32_t set, Vec3 center, float radius, float time, std::vector<SetTriangle>& out) const;
  std::optional<Hit> intersect(const Ray& ray) const;
  bool occluded(const Ray& ray) const;
  SurfacePoint surface(const Hit& hit, const Ray& ray) const;
  /// World position at time `time` of the surface point with the hit's barycentrics (for
  /// motion vectors).
  Vec3 position_at(const Hit& hit, float time) const;
  const TriangleMesh& mesh(uint32_t id) const;
  /// Object-to-world TRS steps of an instanced object (empty for world-space meshes).
  const std::vector<Trs>& instance_steps(uint32_t id) const;
  size_t mesh_count() const;
  /// Record every ray traced from now on into `log` (null stops). Not thread-safe: for
  /// single-threaded benchmark passes only.
  void set_ray_log(std::vector<RayRecord>* log) { log_ = log; }
  /// World bounds of all meshes at all steps (valid after commit()).
  void bounds(Vec3& lo, Vec3& hi) const;
  /// Bytes of vertex and index data handed to Embree.
  size_t geometry_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<RayRecord>* log_ = nullptr;
};

/// Interpolate TRS steps evenly spaced over [0,1] at `time` (lerp, slerp, lerp: what
/// Embree does for quaternion motion).
Trs interpolate_steps(const std::vector<Trs>& steps, float time);

}  // namespace dermis
