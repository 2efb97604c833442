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
  uint32_t mesh = 0;   ///< object id returned by Accel::add / add_instance
  uint32_t prim = 0;   ///< triangle index in that mesh
  int32_t light = -1;  ///< LightShape::light of an area light hit (then mesh and prim mean nothing)
};

/// An area light's shape for ray queries: a parallelogram corner + a edge_u + b edge_v
/// (a, b in [0,1]) emitting on the side of cross(edge_u, edge_v) or on both, or a sphere
/// emitting outwards. Rays find only the emitting side: they pass through the back of a
/// one-sided quad and through a sphere from inside.
struct LightShape {
  enum class Kind { Quad, Sphere } kind = Kind::Quad;
  Vec3 corner, edge_u, edge_v;
  bool two_sided = false;
  Vec3 center;
  float radius = 0;
  int light = -1;  ///< reported in Hit::light
};

/// What a ray query can hit: surfaces only, or surfaces and the area lights of
/// Accel::set_lights (camera and BSDF rays, and shadow rays, which lights occlude so that
/// what a shadow ray sees agrees with what a BSDF ray finds).
enum class HitScope { Surfaces, SurfacesAndLights };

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
  /// Where rays leaving the point start (shadow and bounce rays): p moved to the smooth
  /// surface the shading normals describe, so that a coarse tessellation does not shadow
  /// its own terminator (J. Hanika, "Hacking the Shadow Terminator", Ray Tracing Gems II,
  /// 2021: p projected onto the tangent plane of each corner's normal, the projections
  /// blended by the barycentrics, kept only where that moves p out of the surface on the side
  /// of ns). Equal to p for meshes without normals.
  Vec3 p_offset;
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
  /// Area lights in the scene (after commit(); replaces those of an earlier call; no
  /// add() or add_instance() afterwards). Only queries with HitScope::SurfacesAndLights
  /// see them. Throws RenderFailure on an Embree error.
  void set_lights(const std::vector<LightShape>& lights);
  /// Closest hit; with SurfacesAndLights it may be an area light (Hit::light >= 0).
  std::optional<Hit> intersect(const Ray& ray, HitScope scope = HitScope::Surfaces) const;
  /// Whether anything blocks the ray; `skip_light` (a LightShape::light) does not: the
  /// light a shadow ray goes to, which rounding in the ray's offset origin could otherwise
  /// make occlude itself at its silhouette.
  bool occluded(const Ray& ray, HitScope scope = HitScope::Surfaces, int skip_light = -1) const;
  /// Surface data of a surface hit (not of a light hit).
  SurfacePoint surface(const Hit& hit, const Ray& ray) const;
  /// How fast the surface turns on triangle `prim` of mesh `mesh` at time `time`
  /// (1/length): the largest change of the unit corner normals per unit length along the
  /// triangle's edges, in world units; -1 (unknown) for meshes without normals, whose flat
  /// triangles say nothing of the surface they stand for. On demand (the subsurface
  /// material's adaptive probe axes), not part of surface().
  float curvature(uint32_t mesh, uint32_t prim, float time) const;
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
  /// A box holding every surface point of subsurface set `set` at every time of the frame
  /// (valid after commit()): its meshes' points at all steps (linear motion stays between
  /// them) and, for a rigid instance, the box of its translations grown by its largest scale
  /// times its farthest point from its origin (what any rotation keeps). False for a set
  /// without objects.
  bool probe_set_bounds(uint32_t set, Vec3& lo, Vec3& hi) const;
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
