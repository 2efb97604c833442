#include "src/render/integrator.h"

#include <cmath>
#include <limits>

#include "src/core/frame.h"
#include "src/core/sampling.h"
#include "src/render/direct_light.h"
#include "src/render/hit_point.h"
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
  // why initialized, not assigned: Accel::intersect then writes the hit in place; assigned,
  // its temporary was copied with wide loads over the callee's narrow stores (a store
  // forwarding stall at every ray, 1 % of examples/01_demo).
  Closest c{s.accel.intersect(ray, HitScope::SurfacesAndLights), -1, kInf, {}};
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

/// Scatter at a BSDF surface: next-event estimation and one BSDF sample. `with_time`: the
/// shutter time was drawn from this vertex's net (the first vertex of a blurred frame).
Scatter scatter_bsdf(const RenderScene& s, const Bsdf& bsdf, const ShadingPoint& sp, const Frame& frame, Vec3 wo_local,
                     BounceSampler& bs, bool with_time, uint64_t& rays) {
  // With the time: the light sample and the direction from the vertex's net, joint with the
  // time that moved the point (a moving object's light and shadows). Without: the padded
  // pairs, (0,2)-sequences each, whose 2D stratification is better than the net's pairs 1
  // and 2 (Sobol' dimensions 2-5): 10 % less variance on examples/01_demo.
  Vec2 u_light = with_time ? bs.joint(BounceDim::probe, 1, 0) : bs.get(BounceDim::light);
  Vec2 u_bsdf = with_time ? bs.joint(BounceDim::probe, 2, 0) : bs.get(BounceDim::scatter);
  float u_pick = with_time ? exit_light_pick(bs, 0) : bs.get(BounceDim::pick).x;
  Scatter out;
  out.direct = sample_direct(s, sp, frame, bsdf, wo_local, sp.time, u_pick, u_light, rays);
  auto b = bsdf.sample(wo_local, u_bsdf);
  if (!b || !(b->pdf > 0)) return out;
  Vec3 wi = frame.to_world(b->wi);
  // The shading normal sent it into the surface (as next-event estimation decides).
  if (!sp.offset && dot(wi, sp.ng) <= 0) return out;
  out.next = true;
  out.p = sp.p_offset;
  out.ng = sp.ng;
  out.n_light = frame.n;
  out.wi = wi;
  out.weight = b->weight;
  out.pdf = b->pdf;
  return out;
}

/// Emission reached by a path: camera-visible as is, otherwise weighted against the light
/// sampling strategy that could also have found it.
struct Emission {
  bool from_camera = true;
  float prev_pdf = 0;  ///< solid-angle pdf of the sample that made the ray
  Vec3 prev_p;
  Vec3 prev_n;  ///< the normal next-event estimation chose its light with there (the pmf depends on it)
  float scale = 1;  ///< Scatter::emission_scale of the sample that made the ray
};

float emission_weight(const RenderScene& s, const Emission& e, int light, Vec3 d, float t) {
  if (e.from_camera) return 1;
  return e.scale * bsdf_strategy_weight(s, e.prev_p, e.prev_n, e.prev_pdf, light, d, t);
}

}  // namespace

float footprint_spread(const RenderScene& s) {
  return s.camera->pixel_spread() * std::max(0.125f, 1.0f / std::sqrt(float(std::max(s.settings.spp, 1))));
}

PathResult trace_path(const RenderScene& s, const Ray& camera_ray, Sampler& sampler) {
  PathResult res;
  res.Z = kInf;
  const RenderSettings& set = s.settings;
  const float spread = footprint_spread(s);
  Ray ray = camera_ray;
  Rgb beta{1, 1, 1};
  Emission em;
  float travelled = 0;    // path length so far: the footprint's cone grows with it
  bool sss_path = false;  // the first scattering event was subsurface (sss AOV)
  Rgb surface_light;      // what the first event reflected at the surface (not in the sss AOV)
  for (int depth = 0;; ++depth) {
    Closest c = intersect_all(s, ray);
    ++res.rays;
    if (c.light >= 0) {
      if (depth == 0) res.alpha = 1;
      res.L += beta * c.Le * emission_weight(s, em, c.light, ray.d, c.t);
      break;
    }
    if (!c.hit) {
      for (int li : s.infinite_lights) {
        Rgb Le = s.lights[size_t(li)].Le_infinite(ray.d);
        if (!Le.is_black()) res.L += beta * Le * emission_weight(s, em, li, ray.d, kInf);
      }
      break;
    }
    // Past the first vertex a hit that cannot scatter shows nothing: nothing to look up.
    if (depth > 0 && depth >= set.max_depth) break;
    travelled += c.t;
    float cone = spread * travelled;
    ShadingPoint sp = make_shading_point(s, *c.hit, ray, cone);
    // Past the first hit the textures reach a pixel blurred by the scattering before them.
    if (depth > 0) sp.filter = TextureFilter::coarse;
    const Material& m = s.material(sp.object);
    Vec3 wo = -ray.d;
    const bool subsurface = m.is_subsurface() && depth < m.subsurface.diffuse_depth;
    // Once, jointly: the AOVs and the scattering share them; the coat's roughness only where
    // a coat scatters (deep in a path a subsurface material is a Lambertian).
    const unsigned wanted = Material::kAlbedo | Material::kNormal |
                            (depth < set.max_depth && (subsurface || !m.is_subsurface()) ? Material::kRoughness : 0u);
    const Material::PointInputs in = m.inputs_at(sp, wanted);
    Vec3 n = in.normal;
    if (dot(n, wo) <= 0) n = sp.ns;  // bumped away from the viewer: keep the smooth normal
    Frame frame = Frame::from_normal_tangent(n, sp.dpdu);
    Vec3 wo_local = frame.to_local(wo);
    const Rgb albedo = in.albedo;
    if (depth == 0) {
      res.alpha = 1;
      res.albedo = albedo;
      res.N = n;
      res.Z = s.camera->depth(sp.p, ray.time);
      if (s.motion_vectors) res.motion = screen_motion(s, *c.hit);
    }
    if (depth >= set.max_depth) break;
    BounceSampler bs(sampler, depth);
    Scatter sc;
    if (subsurface)
      sc = scatter_subsurface(s, m, sp, in, frame, wo_local, cone, bs, res.rays);
    else  // deep in a path a subsurface material is shaded as Lambertian with its albedo
      sc = scatter_bsdf(s, m.bsdf(in), sp, frame, wo_local, bs, depth == 0 && s.camera->blurs(), res.rays);
    if (depth == 0) {
      sss_path = sc.subsurface;
      surface_light = sc.surface_direct;
    }
    res.L += beta * sc.direct;
    if (!sc.next) break;
    beta *= sc.weight;
    if (beta.is_black() || !beta.is_finite()) break;
    em = {false, sc.pdf, sc.p, sc.n_light, sc.emission_scale};
    if (depth + 1 >= set.rr_depth) {
      // Russian roulette on the throughput; survivors are reweighted (unbiased).
      float q = std::max(0.05f, 1 - beta.max_component());
      if (bs.get(BounceDim::roulette).x < q) break;
      beta *= 1 / (1 - q);
    }
    ray = Ray{offset_ray_origin(sc.p, sc.ng, sc.wi), sc.wi, 0.0f, kInf, ray.time};
  }
  // Nothing reaches L before the first scattering event: a path that went subsurface there
  // contributes all of its radiance to the sss AOV, but what that event reflected at the
  // surface (the coat light samples a subsurface branch also takes).
  if (sss_path) res.sss = res.L - surface_light;
  return res;
}

}  // namespace dermis
