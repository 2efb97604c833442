#include "geometry/accel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/embree_device.h"
#include "geometry/embree_instance.h"
#include "geometry/light_geometry.h"
#include "src/core/check.h"
#include "src/core/error.h"

namespace dermis {

namespace {

uint64_t next_accel_id() {
  static std::atomic<uint64_t> n{0};
  return ++n;
}

struct Object {
  TriangleMesh mesh;
  std::vector<Trs> steps;           // instanced objects only
  RTCGeometry triangles = nullptr;  // the mesh's triangles (object space when instanced)
  RTCScene local = nullptr;         // the instanced mesh's own scene (main-scene rays)
  RTCGeometry top = nullptr;        // what the main scene holds: `triangles`, or the instance
  // Instanced objects of a subsurface set: a second child scene and instance for the probe
  // scene. Embree runs a context filter only in scenes built with
  // RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION, child scenes of instances included, and ROBUST
  // is per scene too; a separate child keeps both flags off the main scene's traversal.
  RTCScene probe_local = nullptr;
  RTCGeometry probe_top = nullptr;
  int set = -1;
  /// Accel::curvature of each triangle in the mesh's own space, for a mesh of a subsurface
  /// set that does not deform (set_probe_set); empty otherwise (computed per query).
  std::vector<float> curvature;
};

/// All hits along a probe: the context filter records each candidate and rejects it so
/// that traversal goes on (cheaper than re-tracing from each hit).
struct ProbeContext {
  RTCIntersectContext ctx;  // first member: Embree passes a pointer to it
  std::vector<Hit>* hits;
};

void record_hit(const RTCFilterFunctionNArguments* args) {
  auto* pc = reinterpret_cast<const ProbeContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    Hit h;
    h.t = RTCRayN_tfar(args->ray, args->N, i);
    h.u = RTCHitN_u(args->hit, args->N, i);
    h.v = RTCHitN_v(args->hit, args->N, i);
    unsigned inst = RTCHitN_instID(args->hit, args->N, i, 0);
    h.mesh = inst != RTC_INVALID_GEOMETRY_ID ? inst : RTCHitN_geomID(args->hit, args->N, i);
    h.prim = RTCHitN_primID(args->hit, args->N, i);
    pc->hits->push_back(h);
    args->valid[i] = 0;  // reject: keep traversing
  }
}

/// Step index and fraction of `time` among n evenly spaced steps.
void step_of(float time, size_t n, size_t& i, float& f) {
  if (n <= 1) {
    i = 0;
    f = 0;
    return;
  }
  float s = std::clamp(time, 0.0f, 1.0f) * float(n - 1);
  i = std::min(size_t(s), n - 2);
  f = s - float(i);
}

RTCGeometry make_triangles(const TriangleMesh& m, size_t& bytes) {
  RTCGeometry g = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  size_t steps = m.time_steps();
  if (steps > 1) rtcSetGeometryTimeStepCount(g, unsigned(steps));
  for (size_t k = 0; k < steps; ++k) {
    const auto& ps = m.step_positions(k);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, unsigned(k), RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), ps.size()));
    check_embree("allocating a vertex buffer");
    for (size_t i = 0; i < ps.size(); ++i) {
      vb[3 * i] = ps[i].x;
      vb[3 * i + 1] = ps[i].y;
      vb[3 * i + 2] = ps[i].z;
    }
    bytes += ps.size() * 12;
  }
  // One index buffer shared by every time step.
  auto* ib = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.triangle_count()));
  check_embree("allocating an index buffer");
  std::copy(m.indices.begin(), m.indices.end(), ib);
  bytes += m.indices.size() * 4;
  rtcCommitGeometry(g);
  return g;
}

void to_embree(const Ray& r, RTCRay& er, HitScope scope = HitScope::Surfaces) {
  er.org_x = r.o.x;
  er.org_y = r.o.y;
  er.org_z = r.o.z;
  er.dir_x = r.d.x;
  er.dir_y = r.d.y;
  er.dir_z = r.d.z;
  er.tnear = r.tmin;
  er.tfar = r.tmax;
  er.time = r.time;
  er.mask = scope == HitScope::Surfaces ? kSurfaceRayMask : 0xffffffffu;
  er.id = 0;
  er.flags = 0;
}

}  // namespace

RTCGeometry make_embree_instance(RTCDevice device, RTCScene child, const std::vector<Trs>& steps) {
  RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(inst, child);
  rtcSetGeometryTimeStepCount(inst, unsigned(steps.size()));
  for (size_t k = 0; k < steps.size(); ++k) {
    RTCQuaternionDecomposition qd;
    rtcInitQuaternionDecomposition(&qd);
    const Trs& t = steps[k];
    rtcQuaternionDecompositionSetScale(&qd, t.scale.x, t.scale.y, t.scale.z);
    rtcQuaternionDecompositionSetQuaternion(&qd, t.rotate.w, t.rotate.x, t.rotate.y, t.rotate.z);
    rtcQuaternionDecompositionSetTranslation(&qd, t.translate.x, t.translate.y, t.translate.z);
    rtcSetGeometryTransformQuaternion(inst, unsigned(k), &qd);
  }
  rtcCommitGeometry(inst);
  return inst;
}

Trs interpolate_steps(const std::vector<Trs>& steps, float time) {
  if (steps.empty()) return {};
  size_t i;
  float f;
  step_of(time, steps.size(), i, f);
  if (steps.size() == 1) return steps[0];
  const Trs& a = steps[i];
  const Trs& b = steps[i + 1];
  return {lerp(f, a.translate, b.translate), slerp(a.rotate, b.rotate, f), lerp(f, a.scale, b.scale)};
}

struct Accel::Impl {
  /// Which Accel this is, for the per-thread transform cache (an address can be reused).
  uint64_t id = next_accel_id();
  RTCScene scene = nullptr;
  std::vector<Object> objects;
  std::vector<RTCScene> probe_scenes;  // by set id (null for an empty set)
  std::vector<std::pair<Vec3, Vec3>> set_bounds;  // by set id (empty: lo > hi)
  Vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
  size_t bytes = 0;
  LightGeometry lights;
};

namespace {

/// The object-to-world transform of instanced object `object` of `o` at `time`, remembered
/// per thread for the last (Accel, object, time): a path's hits share the camera ray's time,
/// so its camera hit, probe hits and continuation on one moving object interpolate the TRS
/// steps (a slerp and a matrix) once instead of at every surface() and curvature() call. The
/// same values as computing it afresh.
const Transform& instance_transform(uint64_t accel, uint32_t object, const Object& o, float time) {
  struct Cached {
    uint64_t accel = 0;
    uint32_t object = ~0u;
    float time = 0;
    Transform xf;
  };
  static thread_local Cached c;
  if (c.accel != accel || c.object != object || !(c.time == time)) {
    c.xf = interpolate_steps(o.steps, time).transform();
    c.accel = accel;
    c.object = object;
    c.time = time;
  }
  return c.xf;
}

}  // namespace

Accel::Accel() : impl_(std::make_unique<Impl>()) {
  impl_->scene = rtcNewScene(embree_device());
  check_embree("creating a scene");
}

Accel::~Accel() {
  detach_light_geometry(impl_->scene, impl_->lights);
  for (RTCScene p : impl_->probe_scenes)
    if (p) rtcReleaseScene(p);
  for (auto& o : impl_->objects) {
    if (o.probe_top) rtcReleaseGeometry(o.probe_top);
    if (o.probe_local) rtcReleaseScene(o.probe_local);
    if (o.top && o.top != o.triangles) rtcReleaseGeometry(o.top);
    if (o.local) rtcReleaseScene(o.local);
    if (o.triangles) rtcReleaseGeometry(o.triangles);
  }
  if (impl_->scene) rtcReleaseScene(impl_->scene);
}

uint32_t Accel::add(TriangleMesh mesh) {
  DERMIS_CHECK(!impl_->lights.quad_geom && !impl_->lights.sphere_geom);  // lights take the ids after the objects
  for (size_t k = 0; k < mesh.time_steps(); ++k)
    for (const Vec3& p : mesh.step_positions(k)) {
      impl_->lo = vmin(impl_->lo, p);
      impl_->hi = vmax(impl_->hi, p);
    }
  RTCGeometry g = make_triangles(mesh, impl_->bytes);
  uint32_t id = uint32_t(impl_->objects.size());
  rtcAttachGeometryByID(impl_->scene, g, id);
  check_embree("adding a mesh");
  Object o;
  o.mesh = std::move(mesh);
  o.triangles = g;
  o.top = g;
  impl_->objects.push_back(std::move(o));
  return id;
}

uint32_t Accel::add_instance(TriangleMesh mesh, std::vector<Trs> steps) {
  DERMIS_CHECK(steps.size() >= 2);
  DERMIS_CHECK(!impl_->lights.quad_geom && !impl_->lights.sphere_geom);
  DERMIS_CHECK(mesh.time_steps() == 1 || mesh.time_steps() == steps.size());
  RTCScene local = rtcNewScene(embree_device());
  RTCGeometry g = make_triangles(mesh, impl_->bytes);
  rtcAttachGeometryByID(local, g, 0);
  rtcCommitScene(local);
  check_embree("building an instanced mesh");
  RTCGeometry inst = make_embree_instance(embree_device(), local, steps);
  // Conservative world bounds: the object's bounds at each step.
  for (const Trs& t : steps) {
    Transform xf = t.transform();
    for (size_t s = 0; s < mesh.time_steps(); ++s)
      for (const Vec3& p : mesh.step_positions(s)) {
        Vec3 w = xf.point(p);
        impl_->lo = vmin(impl_->lo, w);
        impl_->hi = vmax(impl_->hi, w);
      }
  }
  uint32_t id = uint32_t(impl_->objects.size());
  rtcAttachGeometryByID(impl_->scene, inst, id);
  check_embree("adding an instance");
  Object o;
  o.mesh = std::move(mesh);
  o.steps = std::move(steps);
  o.triangles = g;
  o.local = local;
  o.top = inst;
  impl_->objects.push_back(std::move(o));
  return id;
}

namespace {

/// A box holding object `o` at every time (Accel::probe_set_bounds).
void grow_by_object(const Object& o, Vec3& lo, Vec3& hi) {
  if (o.steps.empty()) {
    for (size_t k = 0; k < o.mesh.time_steps(); ++k)
      for (const Vec3& p : o.mesh.step_positions(k)) {
        lo = vmin(lo, p);
        hi = vmax(hi, p);
      }
    return;
  }
  // World point T(t) + R(t) S(t) p: T(t) on the segments between the steps' translations,
  // |S(t) p| at most the largest scale component times |p|, whatever R(t).
  float reach = 0;
  for (size_t k = 0; k < o.mesh.time_steps(); ++k)
    for (const Vec3& p : o.mesh.step_positions(k)) reach = std::max(reach, length(p));
  float scale = 0;
  for (const Trs& t : o.steps)
    for (int i = 0; i < 3; ++i) scale = std::max(scale, std::abs(t.scale[i]));
  const Vec3 grow(reach * scale);
  for (const Trs& t : o.steps) {
    lo = vmin(lo, t.translate - grow);
    hi = vmax(hi, t.translate + grow);
  }
}

}  // namespace

bool Accel::probe_set_bounds(uint32_t set, Vec3& lo, Vec3& hi) const {
  if (set >= impl_->set_bounds.size()) return false;
  lo = impl_->set_bounds[set].first;
  hi = impl_->set_bounds[set].second;
  return lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z;
}

void Accel::commit() {
  rtcCommitScene(impl_->scene);
  check_embree("building the BVH");
  const float inf = std::numeric_limits<float>::infinity();
  impl_->set_bounds.clear();
  for (size_t id = 0; id < impl_->objects.size(); ++id) {
    Object& o = impl_->objects[id];
    if (o.set < 0) continue;
    if (impl_->probe_scenes.size() <= size_t(o.set)) impl_->probe_scenes.resize(size_t(o.set) + 1, nullptr);
    if (impl_->set_bounds.size() <= size_t(o.set))
      impl_->set_bounds.resize(size_t(o.set) + 1, {Vec3(inf), Vec3(-inf)});
    grow_by_object(o, impl_->set_bounds[size_t(o.set)].first, impl_->set_bounds[size_t(o.set)].second);
    RTCScene& ps = impl_->probe_scenes[size_t(o.set)];
    if (!ps) {
      ps = rtcNewScene(embree_device());
      rtcSetSceneFlags(ps, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    }
    // The same geometry (same id) as in the main scene: one copy of the vertex data.
    RTCGeometry top = o.top;
    if (!o.steps.empty()) {
      // A rigidly moving object: its own probe child scene over the same triangles, and an
      // instance with the same motion steps, so that probes see it at their time.
      if (!o.probe_local) {
        o.probe_local = rtcNewScene(embree_device());
        rtcSetSceneFlags(o.probe_local, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
        rtcAttachGeometryByID(o.probe_local, o.triangles, 0);
        rtcCommitScene(o.probe_local);
        o.probe_top = make_embree_instance(embree_device(), o.probe_local, o.steps);
      }
      top = o.probe_top;
    }
    rtcAttachGeometryByID(ps, top, unsigned(id));
  }
  for (RTCScene ps : impl_->probe_scenes)
    if (ps) rtcCommitScene(ps);
  check_embree("building the subsurface probe scenes");
}

void Accel::probe(uint32_t set, const Ray& segment, std::vector<Hit>& hits) const {
  hits.clear();
  if (set >= impl_->probe_scenes.size() || !impl_->probe_scenes[set]) return;
  if (log_) log_->push_back({segment, false});
  ProbeContext pc;
  rtcInitIntersectContext(&pc.ctx);
  pc.ctx.filter = record_hit;
  pc.hits = &hits;
  RTCRayHit rh;
  to_embree(segment, rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->probe_scenes[set], &pc.ctx, &rh);
  // Determinism: Embree reports hits in traversal order.
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    if (a.t != b.t) return a.t < b.t;
    if (a.mesh != b.mesh) return a.mesh < b.mesh;
    return a.prim < b.prim;
  });
  // A crossing through a shared edge or vertex is reported by each triangle there.
  float eps = 1e-5f * std::max(segment.tmax - segment.tmin, 1e-6f);
  size_t w = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (w > 0 && hits[i].mesh == hits[w - 1].mesh && hits[i].t - hits[w - 1].t <= eps) continue;
    hits[w++] = hits[i];
  }
  hits.resize(w);
}

void Accel::set_lights(const std::vector<LightShape>& lights) {
  attach_light_geometry(impl_->scene, lights, impl_->lights);
  rtcCommitScene(impl_->scene);
  check_embree("building the BVH with the area lights");
}

std::optional<Hit> Accel::intersect(const Ray& ray, HitScope scope) const {
  if (log_) log_->push_back({ray, false});
  LightRayContext ctx;
  rtcInitIntersectContext(&ctx.ctx);
  RTCRayHit rh;
  to_embree(ray, rh.ray, scope);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx.ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  uint32_t id = rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID ? rh.hit.instID[0] : rh.hit.geomID;
  Hit h{rh.ray.tfar, rh.hit.u, rh.hit.v, id, rh.hit.primID};
  if (rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID) h.light = light_of_hit(impl_->lights, rh.hit.geomID, rh.hit.primID);
  return h;
}

bool Accel::occluded(const Ray& ray, HitScope scope, int skip_light) const {
  if (log_) log_->push_back({ray, true});
  LightRayContext ctx;
  rtcInitIntersectContext(&ctx.ctx);
  ctx.skip_light = skip_light;
  RTCRay r;
  to_embree(ray, r, scope);
  rtcOccluded1(impl_->scene, &ctx.ctx, &r);
  return r.tfar < 0;  // Embree sets tfar = -inf on occlusion
}

namespace {

/// Corner positions of a triangle at `time` in the mesh's own space.
void corners_at(const TriangleMesh& m, uint32_t prim, float time, Vec3 p[3]) {
  const uint32_t* tri = &m.indices[3 * size_t(prim)];
  size_t i;
  float f;
  step_of(time, m.time_steps(), i, f);
  const auto& a = m.step_positions(i);
  for (int k = 0; k < 3; ++k) p[k] = a[tri[k]];
  if (m.time_steps() > 1 && f > 0) {
    const auto& b = m.step_positions(i + 1);
    for (int k = 0; k < 3; ++k) p[k] = lerp(f, p[k], b[tri[k]]);
  }
}

/// The largest turn of the unit corner normals per unit length along a triangle's edges;
/// -1 when it is not finite.
float edge_curvature(const Vec3 p[3], const Vec3 n[3]) {
  float kappa = 0;  // why 0, not -1: the corner normals describe the surface
  for (int k = 0; k < 3; ++k) {
    int l = (k + 1) % 3;
    float el2 = length_squared(p[l] - p[k]), a2 = length_squared(n[k]), b2 = length_squared(n[l]);
    if (!(el2 > 0) || !(a2 > 0) || !(b2 > 0)) continue;
    float dn = length(n[l] / std::sqrt(b2) - n[k] / std::sqrt(a2));
    kappa = std::max(kappa, dn / std::sqrt(el2));
  }
  return std::isfinite(kappa) ? kappa : -1.0f;
}

void normals_at(const TriangleMesh& m, uint32_t prim, float time, Vec3 n[3]) {
  size_t i;
  float f;
  step_of(time, m.time_steps(), i, f);
  const Vec3* a = i == 0 ? &m.corner_normals[3 * size_t(prim)] : &m.motion_corner_normals[i - 1][3 * size_t(prim)];
  for (int k = 0; k < 3; ++k) n[k] = a[k];
  if (m.time_steps() > 1 && f > 0 && !m.motion_corner_normals.empty()) {
    const Vec3* b = &m.motion_corner_normals[i][3 * size_t(prim)];
    for (int k = 0; k < 3; ++k) n[k] = lerp(f, n[k], b[k]);
  }
}

}  // namespace

void Accel::set_probe_set(uint32_t object, uint32_t set) {
  DERMIS_CHECK(object < impl_->objects.size());
  Object& o = impl_->objects[object];
  o.set = int(set);
  // why here: only the shading points of subsurface materials ask (once per camera hit,
  // 1.3 % of the painted head's render when computed there), and a mesh that does not
  // deform has the same corners and normals at every time.
  const TriangleMesh& m = o.mesh;
  if (m.time_steps() == 1 && !m.corner_normals.empty() && o.curvature.empty()) {
    o.curvature.resize(m.triangle_count());
    for (size_t t = 0; t < o.curvature.size(); ++t) {
      Vec3 p[3], n[3];
      corners_at(m, uint32_t(t), 0.5f, p);
      normals_at(m, uint32_t(t), 0.5f, n);
      o.curvature[t] = edge_curvature(p, n);
    }
  }
}

SurfacePoint Accel::surface(const Hit& hit, const Ray& ray) const {
  DERMIS_CHECK(hit.light < 0 && hit.mesh < impl_->objects.size());
  const Object& o = impl_->objects[hit.mesh];
  const TriangleMesh& m = o.mesh;
  Vec3 p[3];
  corners_at(m, hit.prim, ray.time, p);
  float b0 = 1 - hit.u - hit.v;
  SurfacePoint s;
  // Barycentric position is more accurate on the surface than o + t d.
  s.p = p[0] * b0 + p[1] * hit.u + p[2] * hit.v;
  Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  s.ng = normalize(cross(e1, e2));
  s.dpdu = e1;
  s.dpdv = cross(s.ng, e1);
  s.ns = s.ng;
  s.p_offset = s.p;
  if (!m.corner_normals.empty()) {
    Vec3 n[3];
    normals_at(m, hit.prim, ray.time, n);
    Vec3 ns = normalize(n[0] * b0 + n[1] * hit.u + n[2] * hit.v);
    if (is_finite(ns) && length_squared(ns) > 0) s.ns = ns;
    // The tangent planes of the corners, blended (Hanika 2021).
    float b[3] = {b0, hit.u, hit.v};
    Vec3 q = s.p;
    for (int k = 0; k < 3; ++k) {
      Vec3 nk = n[k];
      float l2 = length_squared(nk);
      if (!(l2 > 0)) continue;
      Vec3 tk = s.p - nk * (dot(s.p - p[k], nk) / l2);
      q = q + (tk - s.p) * b[k];
    }
    // Only outwards (seen from the side ns points to): in concave regions the flat triangle
    // is already outside the smooth surface.
    Vec3 side = dot(s.ng, s.ns) < 0 ? -s.ng : s.ng;
    if (is_finite(q) && dot(q - s.p, side) > 0) s.p_offset = q;
  }
  if (!m.corner_uvs.empty()) {
    const Vec2* t = &m.corner_uvs[3 * size_t(hit.prim)];
    s.uv = t[0] * b0 + t[1] * hit.u + t[2] * hit.v;
    // dp = dpdu du + dpdv dv along both edges from corner 0 (pbrt's triangle derivatives).
    Vec2 d1 = t[1] - t[0], d2 = t[2] - t[0];
    float det = d1.x * d2.y - d1.y * d2.x;
    if (std::abs(det) > 1e-12f) {
      float inv = 1 / det;
      Vec3 du = (e1 * d2.y - e2 * d1.y) * inv, dv = (e2 * d1.x - e1 * d2.x) * inv;
      if (is_finite(du) && is_finite(dv) && length_squared(cross(du, dv)) > 0) {
        s.dpdu = du;
        s.dpdv = dv;
        s.has_uv_derivatives = true;
      }
    }
  } else {
    s.uv = {hit.u, hit.v};
  }
  if (!o.steps.empty()) {
    const Transform& xf = instance_transform(impl_->id, hit.mesh, o, ray.time);
    s.p = xf.point(s.p);
    s.p_offset = xf.point(s.p_offset);
    s.ng = normalize(xf.normal(s.ng));
    s.ns = normalize(xf.normal(s.ns));
    s.dpdu = xf.vector(s.dpdu);
    s.dpdv = xf.vector(s.dpdv);
  }
  // The geometric normal follows the shading normal's side: OBJ normals, not the
  // winding, say which side is out.
  if (dot(s.ng, s.ns) < 0) s.ng = -s.ng;
  return s;
}

float Accel::curvature(uint32_t mesh, uint32_t prim, float time) const {
  DERMIS_CHECK(mesh < impl_->objects.size());
  const Object& o = impl_->objects[mesh];
  const TriangleMesh& m = o.mesh;
  if (m.corner_normals.empty()) return -1;
  Vec3 p[3];
  float kappa;
  if (!o.curvature.empty()) {
    kappa = o.curvature[prim];
  } else {
    Vec3 n[3];
    corners_at(m, prim, time, p);
    normals_at(m, prim, time, n);
    kappa = edge_curvature(p, n);
  }
  if (!(kappa >= 0)) return -1;
  if (kappa > 0 && !o.steps.empty()) {
    // Lengths scale with the instance's transform, the normals' turn does not.
    if (!o.curvature.empty()) corners_at(m, prim, time, p);
    Vec3 e = p[1] - p[0];
    float el = length(e), wl = length(instance_transform(impl_->id, mesh, o, time).vector(e));
    if (el > 0 && wl > 0) kappa *= el / wl;
  }
  return kappa;
}

Vec3 Accel::position_at(const Hit& hit, float time) const {
  const Object& o = impl_->objects[hit.mesh];
  Vec3 p[3];
  corners_at(o.mesh, hit.prim, time, p);
  Vec3 q = p[0] * (1 - hit.u - hit.v) + p[1] * hit.u + p[2] * hit.v;
  if (!o.steps.empty()) q = instance_transform(impl_->id, hit.mesh, o, time).point(q);
  return q;
}

// Triangles of a subsurface set near a point (the subsurface reference estimator's
// candidates): an Embree point query visits every primitive of the set's probe scene whose
// bounds meet the query sphere at the query's time; each is then tested exactly in world
// space at that time.

namespace {

struct NearQuery {
  const std::vector<Object>* objects;
  Vec3 center;
  float radius;
  float time;
  std::vector<SetTriangle>* out;
  // The last instanced object's transform at `time` (the instance's TRS interpolated as
  // Accel::surface does), computed once per object rather than per triangle.
  unsigned cached = ~0u;
  Transform xf;
};

bool collect_near(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<NearQuery*>(args->userPtr);
  // Inside an instance the geometry id is the child scene's (0); the object is the instance.
  unsigned object = args->context->instStackSize > 0 ? args->context->instID[0] : args->geomID;
  if (object >= q->objects->size()) return false;
  SetTriangle t;
  t.object = object;
  t.prim = args->primID;
  const Object& o = (*q->objects)[object];
  corners_at(o.mesh, t.prim, q->time, t.p);
  if (!o.steps.empty()) {
    if (q->cached != object) {
      q->xf = interpolate_steps(o.steps, q->time).transform();
      q->cached = object;
    }
    for (Vec3& c : t.p) c = q->xf.point(c);
  }
  t.distance = length(closest_point_on_triangle(q->center, t.p[0], t.p[1], t.p[2]) - q->center);
  if (t.distance <= q->radius) q->out->push_back(t);
  return false;  // the query radius is left as it is
}

}  // namespace

Vec3 closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  // Which Voronoi region of the triangle p lies in, from the dot products of p with the
  // edges: a vertex region, an edge region, else the face (C. Ericson, "Real-Time Collision
  // Detection", 2005, sec. 5.1.5).
  auto by_regions = [&]() -> Vec3 {
    Vec3 ab = b - a, ac = c - a, ap = p - a;
    float d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    Vec3 bp = p - b;
    float d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    Vec3 cp = p - c;
    float d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    float va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    float sum = va + vb + vc;
    return a + ab * (vb / sum) + ac * (vc / sum);
  };
  Vec3 q = by_regions();
  if (is_finite(q)) return q;
  // A degenerate triangle (0 / 0 above): the nearest point of its three edges.
  auto on_segment = [&](Vec3 s0, Vec3 s1) {
    Vec3 e = s1 - s0;
    float l2 = dot(e, e);
    return s0 + e * (l2 > 0 ? std::clamp(dot(p - s0, e) / l2, 0.0f, 1.0f) : 0.0f);
  };
  Vec3 best = on_segment(a, b);
  for (Vec3 e : {on_segment(b, c), on_segment(c, a)})
    if (length_squared(e - p) < length_squared(best - p)) best = e;
  return best;
}

void Accel::set_triangles_near(uint32_t set, Vec3 center, float radius, float time,
                               std::vector<SetTriangle>& out) const {
  out.clear();
  if (set >= impl_->probe_scenes.size() || !impl_->probe_scenes[set] || !(radius >= 0)) return;
  NearQuery nq{&impl_->objects, center, radius, std::clamp(time, 0.0f, 1.0f), &out, ~0u, Transform{}};
  RTCPointQuery q;
  q.x = center.x;
  q.y = center.y;
  q.z = center.z;
  // why: Embree culls with its own interpolation of instance motion; a slightly larger
  // query keeps a triangle that touches the sphere by a rounding error, and the exact test
  // above decides.
  q.radius = radius * (1 + 1e-3f) + 1e-6f;
  q.time = nq.time;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->probe_scenes[set], &q, &ctx, collect_near, &nq);
  // Determinism: Embree visits primitives in traversal order, and a primitive referenced
  // by two leaves would be visited twice. Sorted by a (object, prim) key with the index.
  static thread_local std::vector<std::pair<uint64_t, uint32_t>> keys;
  static thread_local std::vector<SetTriangle> sorted;
  keys.clear();
  for (size_t i = 0; i < out.size(); ++i) keys.push_back({uint64_t(out[i].object) << 32 | out[i].prim, uint32_t(i)});
  std::sort(keys.begin(), keys.end());
  sorted.clear();
  for (size_t i = 0; i < keys.size(); ++i)
    if (i == 0 || keys[i].first != keys[i - 1].first) sorted.push_back(out[keys[i].second]);
  out.swap(sorted);
}

const TriangleMesh& Accel::mesh(uint32_t id) const {
  DERMIS_CHECK(id < impl_->objects.size());
  return impl_->objects[id].mesh;
}
const std::vector<Trs>& Accel::instance_steps(uint32_t id) const {
  DERMIS_CHECK(id < impl_->objects.size());
  return impl_->objects[id].steps;
}
size_t Accel::mesh_count() const { return impl_->objects.size(); }
size_t Accel::geometry_bytes() const { return impl_->bytes; }
void Accel::bounds(Vec3& lo, Vec3& hi) const {
  lo = impl_->lo;
  hi = impl_->hi;
}

}  // namespace dermis
