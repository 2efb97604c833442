#pragma once
/// Next-event estimation at a surface point for any lobe with local-frame eval/pdf: one
/// light chosen by the scene's LightSampler at the point and its geometric normal, a
/// shadow ray (which area lights occlude, as they stop BSDF rays), and the power heuristic
/// against the lobe's own sampling (Veach 1997, ch. 9), with the light's selection
/// probability in the light strategy's density.

#include <cmath>
#include <limits>

#include "src/core/check.h"
#include "src/core/frame.h"
#include "src/core/sampling.h"
#include "src/render/render_scene.h"

namespace dermis {

/// MIS weight of one strategy for a sample with density pdf_this under it and pdf_other
/// under the other. A BSDF sample of a light that light sampling never chooses there
/// (pdf_other = 0: a constant environment left to BSDF sampling, a light of zero
/// importance) has weight 1 whatever the strategy: BSDF sampling is then its only estimate.
inline float strategy_weight(DirectStrategy st, bool light_strategy, float pdf_this, float pdf_other) {
  if (!light_strategy && !(pdf_other > 0)) return 1.0f;
  switch (st) {
    case DirectStrategy::Mis:
      return power_heuristic(pdf_this, pdf_other);
    case DirectStrategy::LightOnly:
      return light_strategy ? 1.0f : 0.0f;
    case DirectStrategy::BsdfOnly:
      return light_strategy ? 0.0f : 1.0f;
  }
  return 0;
}

/// `lobe.eval(wo, wi)` (f without the cosine) and `lobe.pdf(wo, wi)` in the local frame.
template <class Lobe>
Rgb sample_direct(const RenderScene& s, const ShadingPoint& sp, const Frame& frame, const Lobe& lobe, Vec3 wo_local,
                  float time, float u_pick, Vec2 u, uint64_t& rays) {
  if (s.lights.empty() || s.strategy == DirectStrategy::BsdfOnly) return {};
  DERMIS_CHECK(s.light_sampler && s.committed_lights == s.lights.size());  // RenderScene::commit_lights()
  // Chosen and sampled from where the shadow ray starts (the terminator offset), with the
  // lobe's own normal: a reflection lobe receives around the shading frame's normal, which
  // may face a light below the triangle's plane (a light culled by the geometric normal
  // would leave the terminator dark). The same normal warps a rectangle's samples towards
  // it (Light::sample). The emission MIS weight evaluates both densities at the same point
  // and normal (Scatter::p, Scatter::n_light).
  auto picked = s.light_sampler->sample(sp.p_offset, frame.n, u_pick);
  if (!picked || !(picked->pmf > 0)) return {};
  const Light& light = s.lights[size_t(picked->light)];
  auto ls = light.sample(sp.p_offset, u, frame.n);
  if (!ls || !(ls->pdf > 0) || ls->Li.is_black()) return {};
  // Below the triangle: a leak from the surface itself, unless the ray starts on the smooth
  // surface off the triangle (the terminator offset), where the shadow ray decides.
  if (!sp.offset && dot(ls->wi, sp.ng) <= 0) return {};
  Vec3 wi_local = frame.to_local(ls->wi);
  Rgb f = lobe.eval(wo_local, wi_local);
  if (f.is_black()) return {};
  Ray shadow;
  shadow.o = offset_ray_origin(sp.p_offset, sp.ng, ls->wi);
  shadow.d = ls->wi;
  shadow.time = time;
  // Stop short of the sampled point, measured from the offset origin (the light itself
  // is skipped: its own silhouette does not shadow it).
  shadow.tmax = std::isfinite(ls->dist) ? (ls->dist - dot(shadow.o - sp.p, ls->wi)) * (1 - 1e-4f)
                                        : std::numeric_limits<float>::infinity();
  ++rays;
  if (s.accel.occluded(shadow, HitScope::SurfacesAndLights, picked->light)) return {};
  float pick = picked->pmf;
  float w = ls->delta ? 1.0f : strategy_weight(s.strategy, true, ls->pdf * pick, lobe.pdf(wo_local, wi_local));
  return f * ls->Li * (std::abs(wi_local.z) * w / (ls->pdf * pick));
}

/// The BSDF strategy's MIS weight for emission of `light` reached from p along d (at
/// distance t; infinity for lights at infinity) by a direction sampled with solid-angle
/// density `pdf`, against the light strategy of next-event estimation at p with normal
/// n_light (its choice of the light there and the light's own density).
inline float bsdf_strategy_weight(const RenderScene& s, Vec3 p, Vec3 n_light, float pdf, int light, Vec3 d, float t) {
  float pick = s.light_sampler ? s.light_sampler->pmf(p, n_light, light) : 0.0f;
  if (!(pick > 0)) return strategy_weight(s.strategy, false, pdf, 0);
  return strategy_weight(s.strategy, false, pdf, pick * s.lights[size_t(light)].pdf(p, d, t, n_light));
}

/// The emission of every light at infinity along d, each times the BSDF strategy's weight
/// (bsdf_strategy_weight) for a direction from p with solid-angle density `pdf`.
inline Rgb infinite_emission_weighted(const RenderScene& s, Vec3 p, Vec3 n_light, float pdf, Vec3 d) {
  Rgb L;
  for (int li : s.infinite_lights) {
    Rgb Le = s.lights[size_t(li)].Le_infinite(d);
    if (!Le.is_black())
      L += Le * bsdf_strategy_weight(s, p, n_light, pdf, li, d, std::numeric_limits<float>::infinity());
  }
  return L;
}

/// The BSDF strategy of next-event estimation traced as a ray of its own: the emission a ray
/// from sp along wi (world space, sampled with solid-angle density `pdf`) reaches, times its
/// MIS weight against the light strategy at sp with normal n_light. For a lobe whose
/// directions the path does not always continue with (a subsurface entry's coat): the path
/// then finds its emission in the continuation, and both would count it.
inline Rgb emission_along(const RenderScene& s, const ShadingPoint& sp, Vec3 n_light, Vec3 wi, float pdf, float time,
                          uint64_t& rays) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const Ray ray{offset_ray_origin(sp.p_offset, sp.ng, wi), wi, 0.0f, kInf, time};
  ++rays;
  if (auto hit = s.accel.intersect(ray, HitScope::SurfacesAndLights)) {
    if (hit->light < 0) return {};
    return s.lights[size_t(hit->light)].radiance() *
           bsdf_strategy_weight(s, sp.p_offset, n_light, pdf, hit->light, wi, hit->t);
  }
  return infinite_emission_weighted(s, sp.p_offset, n_light, pdf, wi);
}

}  // namespace dermis
