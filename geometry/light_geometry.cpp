#include "geometry/light_geometry.h"

#include <cmath>
#include <limits>

#include "geometry/embree_device.h"

namespace dermis {

namespace {

int skipped_light(const RTCIntersectContext* ctx) { return reinterpret_cast<const LightRayContext*>(ctx)->skip_light; }

/// Rejects hits on the back of one-sided quads and on the skipped light (intersect and
/// occluded filter).
void quad_filter(const RTCFilterFunctionNArguments* args) {
  const auto* g = static_cast<const LightGeometry*>(args->geometryUserPtr);
  int skip = skipped_light(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const LightGeometry::Quad& q = g->quads[RTCHitN_primID(args->hit, args->N, i)];
    if (q.light == skip) {
      args->valid[i] = 0;
      continue;
    }
    if (q.two_sided) continue;
    Vec3 d{RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
           RTCRayN_dir_z(args->ray, args->N, i)};
    if (dot(d, q.n) >= 0) args->valid[i] = 0;
  }
}

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* g = static_cast<const LightGeometry*>(args->geometryUserPtr);
  const LightGeometry::Sphere& s = g->spheres[args->primID];
  // why: a relative margin so that rounding in the intersection never falls outside.
  float r = s.r * (1 + 1e-5f);
  args->bounds_o->lower_x = s.c.x - r;
  args->bounds_o->lower_y = s.c.y - r;
  args->bounds_o->lower_z = s.c.z - r;
  args->bounds_o->upper_x = s.c.x + r;
  args->bounds_o->upper_y = s.c.y + r;
  args->bounds_o->upper_z = s.c.z + r;
}

/// Distance to the near side of a sphere seen from outside, in (tnear, tfar), or -1.
/// The discriminant is r^2 minus the squared distance from the centre to the line
/// (Haines et al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems
/// 2019), which keeps small or distant spheres accurate.
float sphere_near_hit(const LightGeometry::Sphere& s, Vec3 o, Vec3 d, float tnear, float tfar) {
  Vec3 f = o - s.c;
  float a = dot(d, d);
  if (!(a > 0)) return -1;
  float c = dot(f, f) - s.r * s.r;
  if (c <= 0) return -1;  // from inside: no emission inwards, the ray passes
  float b = dot(f, d);
  if (b >= 0) return -1;  // moving away from the centre while outside: no hit ahead
  Vec3 l = f - d * (b / a);
  float disc = s.r * s.r - dot(l, l);
  if (disc < 0) return -1;
  float q = -(b - std::sqrt(a * disc));  // b < 0: no cancellation
  float t = c / q;                       // the near root
  return t > tnear && t < tfar ? t : -1;
}

void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* g = static_cast<const LightGeometry*>(args->geometryUserPtr);
  const LightGeometry::Sphere& s = g->spheres[args->primID];
  if (s.light == skipped_light(args->context)) return;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (!(RTCRayN_mask(ray, args->N, i) & kLightMask)) continue;
    Vec3 o{RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i)};
    Vec3 d{RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i)};
    float t = sphere_near_hit(s, o, d, RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i));
    if (t < 0) continue;
    Vec3 n = o + d * t - s.c;
    RTCRayN_tfar(ray, args->N, i) = t;
    RTCHitN_Ng_x(hit, args->N, i) = n.x;
    RTCHitN_Ng_y(hit, args->N, i) = n.y;
    RTCHitN_Ng_z(hit, args->N, i) = n.z;
    RTCHitN_u(hit, args->N, i) = 0;
    RTCHitN_v(hit, args->N, i) = 0;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* g = static_cast<const LightGeometry*>(args->geometryUserPtr);
  const LightGeometry::Sphere& s = g->spheres[args->primID];
  if (s.light == skipped_light(args->context)) return;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (!(RTCRayN_mask(args->ray, args->N, i) & kLightMask)) continue;
    Vec3 o{RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
           RTCRayN_org_z(args->ray, args->N, i)};
    Vec3 d{RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
           RTCRayN_dir_z(args->ray, args->N, i)};
    float t = sphere_near_hit(s, o, d, RTCRayN_tnear(args->ray, args->N, i), RTCRayN_tfar(args->ray, args->N, i));
    if (t >= 0) RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

}  // namespace

void detach_light_geometry(RTCScene scene, LightGeometry& g) {
  if (g.quad_geom) {
    rtcDetachGeometry(scene, g.quad_id);
    rtcReleaseGeometry(g.quad_geom);
  }
  if (g.sphere_geom) {
    rtcDetachGeometry(scene, g.sphere_id);
    rtcReleaseGeometry(g.sphere_geom);
  }
  g = LightGeometry{};
}

void attach_light_geometry(RTCScene scene, const std::vector<LightShape>& shapes, LightGeometry& g) {
  detach_light_geometry(scene, g);
  std::vector<const LightShape*> quads;
  for (const LightShape& s : shapes) {
    if (s.kind == LightShape::Kind::Quad) {
      quads.push_back(&s);
      g.quads.push_back({normalize(cross(s.edge_u, s.edge_v)), s.two_sided, s.light});
    } else {
      g.spheres.push_back({s.center, s.radius, s.light});
    }
  }
  if (!quads.empty()) {
    RTCGeometry q = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_QUAD);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(q, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * quads.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(q, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), quads.size()));
    check_embree("allocating light quads");
    for (size_t i = 0; i < quads.size(); ++i) {
      const LightShape& s = *quads[i];
      // Around the parallelogram: corner, +u, +u+v, +v.
      Vec3 c[4] = {s.corner, s.corner + s.edge_u, s.corner + s.edge_u + s.edge_v, s.corner + s.edge_v};
      for (int k = 0; k < 4; ++k) {
        vb[12 * i + 3 * k] = c[k].x;
        vb[12 * i + 3 * k + 1] = c[k].y;
        vb[12 * i + 3 * k + 2] = c[k].z;
        ib[4 * i + k] = unsigned(4 * i + k);
      }
    }
    rtcSetGeometryMask(q, kLightMask);
    rtcSetGeometryUserData(q, &g);
    rtcSetGeometryIntersectFilterFunction(q, quad_filter);
    rtcSetGeometryOccludedFilterFunction(q, quad_filter);
    rtcCommitGeometry(q);
    g.quad_geom = q;
    g.quad_id = rtcAttachGeometry(scene, q);
    check_embree("adding light quads");
  }
  if (!g.spheres.empty()) {
    RTCGeometry s = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(s, unsigned(g.spheres.size()));
    rtcSetGeometryUserData(s, &g);
    rtcSetGeometryMask(s, kLightMask);
    rtcSetGeometryBoundsFunction(s, sphere_bounds, nullptr);
    rtcSetGeometryIntersectFunction(s, sphere_intersect);
    rtcSetGeometryOccludedFunction(s, sphere_occluded);
    rtcCommitGeometry(s);
    g.sphere_geom = s;
    g.sphere_id = rtcAttachGeometry(scene, s);
    check_embree("adding light spheres");
  }
}

int light_of_hit(const LightGeometry& g, unsigned geom_id, unsigned prim) {
  if (geom_id == g.quad_id && g.quad_geom) return g.quads[prim].light;
  if (geom_id == g.sphere_id && g.sphere_geom) return g.spheres[prim].light;
  return -1;
}

}  // namespace dermis
