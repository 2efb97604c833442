#include "src/render/integrator.h"

#include <cmath>
#include <limits>

#include "src/core/frame.h"
#include "src/core/sampling.h"
#include "src/render/direct_light.h"
#include "src/render/subsurface.h"

namespace dermis {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Closest surface or area light along a ray.
struct Closest {
  std::optional<Hit> hit;
  int light = -1;  ///< area light index when it is closer than any surface
  float t = kInf;
  Rgb Le;
};

Closest intersect_all(const RenderScene& s, const Ray& ray) {
  Closest c;
  c.hit = s.accel.intersect(ray, HitScope::SurfacesAndLights);
  if (!c.hit) return c;
  c.t = c.hit->t;
  if (c.hit->light >= 0) {
    c.light = c.hit->light;
    c.Le = s.lights[size_t(c.light)].radiance();
    c.hit.reset();
  }
  return c;
}

/// Where the hit's surface point is on screen at the interval's open and close, as pixels
/// per frame (+y up, the compositing convention).
Vec2 screen_motion(const RenderScene& s, const Hit& hit) {
  const MotionInterval& iv = s.camera->interval();
  if (!(iv.length() > 0)) return {};
  Vec2 r0, r1;
  if (!s.camera->project(s.accel.position_at(hit, 0), 0, r0) || !s.camera->project(s.accel.position_at(hit, 1), 1, r1))
    return {};
  return {(r1.x - r0.x) / iv.length(), -(r1.y - r0.y) / iv.length()};
}

/// Scatter at a BSDF surface: next-event estimation and one BSDF sample.
Scatter scatter_bsdf(const RenderScene& s, const Bsdf& bsdf, const SurfacePoint& sp, const Frame& frame, Vec3 wo_local,
                     float time, Sampler& sampler, uint32_t dim, uint64_t& rays) {
  sampler.set_dimension(dim);
  Vec2 u_pick = sampler.next_2d();
  Vec2 u_light = sampler.next_2d();
  Vec2 u_bsdf = sampler.next_2d();
  Scatter out;
  out.direct = sample_direct(s, sp, frame, bsdf, wo_local, time, u_pick.x, u_light, rays);
  auto bs = bsdf.sample(wo_local, u_pick.y, u_bsdf);
  if (!bs || !(bs->pdf > 0)) return out;
  Vec3 wi = frame.to_world(bs->wi);
  if (dot(wi, sp.ng) <= 0) return out;  // the shading normal sent it into the surface
  out.next = true;
  out.p = sp.p;
  out.ng = sp.ng;
  out.wi = wi;
  out.weight = bs->weight;
  out.pdf = bs->pdf;
  return out;
}

}  // namespace

PathResult trace_path(const RenderScene& s, const Ray& camera_ray, Sampler& sampler) {
  PathResult res;
  res.Z = kInf;
  const RenderSettings& set = s.settings;
  Ray ray = camera_ray;
  Rgb beta{1, 1, 1};
  float prev_pdf = 0;       // solid-angle pdf of the sample that made `ray`
  bool from_camera = true;  // no MIS for what the camera sees directly
  bool sss_path = false;    // the first scattering event was subsurface (sss AOV)
  Vec3 prev_p, prev_n;      // where the sample that made `ray` was taken (for the light pmf)
  auto pick = [&](int light) { return s.light_sampler ? s.light_sampler->pmf(prev_p, prev_n, light) : 0.0f; };
  for (int depth = 0;; ++depth) {
    Closest c = intersect_all(s, ray);
    ++res.rays;
    if (c.light >= 0) {
      if (depth == 0) res.alpha = 1;
      float w = from_camera ? 1.0f
                            : strategy_weight(s.strategy, false, prev_pdf,
                                              pick(c.light) * s.lights[c.light].pdf(prev_p, ray.d, c.t));
      res.L += beta * c.Le * w;
      break;
    }
    if (!c.hit) {
      for (int li : s.infinite_lights) {
        Rgb Le = s.lights[li].Le_infinite(ray.d);
        if (Le.is_black()) continue;
        float w = from_camera
                      ? 1.0f
                      : strategy_weight(s.strategy, false, prev_pdf, pick(li) * s.lights[li].pdf(prev_p, ray.d, kInf));
        res.L += beta * Le * w;
      }
      break;
    }
    SurfacePoint sp = s.accel.surface(*c.hit, ray);
    Vec3 wo = -ray.d;
    // Which side of the mesh's own orientation the path is on: a subsurface exit point
    // faces out on the same side of its surface (consistently wound meshes).
    float side = dot(sp.ng, wo) < 0 ? -1.0f : 1.0f;
    // Two-sided shading: both normals face the viewer.
    if (dot(sp.ng, wo) < 0) {
      sp.ng = -sp.ng;
      sp.ns = -sp.ns;
    }
    if (dot(sp.ns, wo) <= 0) sp.ns = sp.ng;  // shading normal facing away: fall back
    Frame frame = Frame::from_normal_tangent(sp.ns, sp.dpdu);
    Vec3 wo_local = frame.to_local(wo);
    int mesh = int(c.hit->mesh);
    const SubsurfaceMaterial* sss = s.subsurface(mesh);
    if (depth == 0) {
      res.alpha = 1;
      res.albedo = sss ? sss->albedo : s.bsdf(mesh, sp.uv).albedo();
      res.N = sp.ns;
      res.Z = s.camera->depth(sp.p, ray.time);
      if (s.motion_vectors) res.motion = screen_motion(s, *c.hit);
    }
    if (depth >= set.max_depth) break;
    uint32_t dim = kCameraDims + uint32_t(depth) * kDimsPerBounce;
    Scatter sc;
    if (sss && depth < sss->diffuse_depth) {
      sc = scatter_subsurface(s, *sss, sp, frame, wo_local, side, ray.time, sampler, dim, res.rays);
    } else {
      // Deep in a path a subsurface material is shaded as Lambertian with its albedo.
      Bsdf bsdf = sss ? Bsdf::diffuse(sss->albedo) : s.bsdf(mesh, sp.uv);
      sc = scatter_bsdf(s, bsdf, sp, frame, wo_local, ray.time, sampler, dim, res.rays);
    }
    if (depth == 0) sss_path = sc.subsurface;
    res.L += beta * sc.direct;
    if (!sc.next) break;
    beta *= sc.weight;
    if (beta.is_black() || !beta.is_finite()) break;
    prev_pdf = sc.pdf;
    prev_p = sc.p;
    prev_n = sc.ng;
    from_camera = false;
    if (depth + 1 >= set.rr_depth) {
      // Russian roulette on the throughput; survivors are reweighted (unbiased).
      sampler.set_dimension(dim + 3);
      float q = std::max(0.05f, 1 - beta.max_component());
      if (sampler.next_2d().x < q) break;
      beta *= 1 / (1 - q);
    }
    ray = Ray{offset_ray_origin(sc.p, sc.ng, sc.wi), sc.wi, 0.0f, kInf, ray.time};
  }
  // Nothing reaches L before the first scattering event: a path that went subsurface there
  // contributes all of its radiance to the sss AOV.
  if (sss_path) res.sss = res.L;
  return res;
}

}  // namespace dermis
