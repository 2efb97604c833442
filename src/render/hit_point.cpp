#include "src/render/hit_point.h"

#include <algorithm>
#include <cmath>

#include "src/core/frame.h"
#include "src/render/render_scene.h"

namespace dermis {

namespace {

ShadingPoint from_surface(const SurfacePoint& g, const Hit& hit, float time) {
  ShadingPoint sp;
  sp.p = g.p;
  sp.p_offset = g.p_offset;
  sp.offset = !(g.p_offset.x == g.p.x && g.p_offset.y == g.p.y && g.p_offset.z == g.p.z);
  sp.ng = g.ng;
  sp.ns = g.ns;
  sp.dpdu = g.dpdu;
  sp.dpdv = g.dpdv;
  sp.uv = g.uv;
  sp.has_uv_derivatives = g.has_uv_derivatives;
  sp.object = hit.mesh;
  sp.prim = hit.prim;
  sp.time = time;
  return sp;
}

/// duvdx, duvdy from the footprint's axes dpdx, dpdy in the tangent plane (least squares
/// against dpdu, dpdv: the axes need not lie exactly in their span).
void set_uv_footprint(ShadingPoint& sp, Vec3 dpdx, Vec3 dpdy) {
  if (!sp.has_uv_derivatives) return;
  float a = dot(sp.dpdu, sp.dpdu), b = dot(sp.dpdu, sp.dpdv), c = dot(sp.dpdv, sp.dpdv);
  float det = a * c - b * b;
  if (!(std::abs(det) > 1e-20f)) return;
  auto solve = [&](Vec3 d) {
    float ru = dot(sp.dpdu, d), rv = dot(sp.dpdv, d);
    Vec2 uv{(c * ru - b * rv) / det, (a * rv - b * ru) / det};
    return std::isfinite(uv.x) && std::isfinite(uv.y) ? uv : Vec2{};
  };
  sp.duvdx = solve(dpdx);
  sp.duvdy = solve(dpdy);
}

/// A unit tangent at sp: `dir` projected on the tangent plane, else dpdu's projection.
Vec3 tangent_towards(const ShadingPoint& sp, Vec3 dir) {
  Vec3 n = sp.ng;
  Vec3 t = dir - n * dot(dir, n);
  float l = length(t);
  if (l > 1e-6f) return t / l;
  t = sp.dpdu - n * dot(sp.dpdu, n);
  l = length(t);
  if (l > 1e-12f) return t / l;
  Vec3 s, u;
  orthonormal_basis(n, s, u);
  return s;
}

}  // namespace

ShadingPoint make_shading_point(const RenderScene& s, const Hit& hit, const Ray& ray, float cone_width) {
  ShadingPoint sp = from_surface(s.accel.surface(hit, ray), hit, ray.time);
  if (!s.terminator_offset) sp.p_offset = sp.p, sp.offset = false;
  Vec3 wo = -ray.d;
  // Which side of the mesh's own orientation the path is on: a subsurface exit point
  // faces out on the same side of its surface (consistently wound meshes).
  sp.side = dot(sp.ng, wo) < 0 ? -1.0f : 1.0f;
  // Two-sided shading: both normals face the viewer. The terminator offset moved the point
  // out on the side the normals point to: from the other side, rays start at the surface.
  if (sp.side < 0) {
    sp.ng = -sp.ng;
    sp.ns = -sp.ns;
    sp.p_offset = sp.p;
    sp.offset = false;
  }
  if (dot(sp.ns, wo) <= 0) sp.ns = sp.ng;  // shading normal facing away: fall back
  if (cone_width > 0) {
    float cos_theta = std::abs(dot(ray.d, sp.ng));
    Vec3 t1 = tangent_towards(sp, ray.d), t2 = cross(sp.ng, t1);
    // why: at grazing angles the footprint grows without bound; 20x is blurry enough.
    set_uv_footprint(sp, t1 * (cone_width / std::max(cos_theta, 0.05f)), t2 * cone_width);
  }
  return sp;
}

ShadingPoint make_probe_point(const RenderScene& s, const Hit& hit, const Ray& probe, float side, float cone_width) {
  ShadingPoint sp = from_surface(s.accel.surface(hit, probe), hit, probe.time);
  if (!s.terminator_offset) sp.p_offset = sp.p, sp.offset = false;
  sp.side = side;
  if (side < 0) {
    sp.ng = -sp.ng;
    sp.ns = -sp.ns;
    sp.p_offset = sp.p;
    sp.offset = false;
  }
  if (cone_width > 0) {
    Vec3 t1 = tangent_towards(sp, sp.dpdu), t2 = cross(sp.ng, t1);
    set_uv_footprint(sp, t1 * cone_width, t2 * cone_width);
  }
  // why coarse: what a probe hit's textures give (entry albedo, the exit lighting through
  // its bumped normal) reaches the pixel blurred by the profile.
  sp.filter = TextureFilter::coarse;
  return sp;
}

}  // namespace dermis
