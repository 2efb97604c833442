#pragma once
/// Next-event estimation at a surface point for any lobe with local-frame eval/pdf: one
/// light chosen uniformly, a shadow ray, and the power heuristic against the lobe's own
/// sampling (Veach 1997, ch. 9).

#include <cmath>
#include <limits>

#include "src/core/frame.h"
#include "src/core/sampling.h"
#include "src/render/render_scene.h"

namespace dermis {

inline float strategy_weight(DirectStrategy st, bool light_strategy, float pdf_this, float pdf_other) {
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
  int n = int(s.lights.size());
  int li = std::min(int(u_pick * float(n)), n - 1);
  const Light& light = s.lights[li];
  auto ls = light.sample(sp.p_offset, u);  // lit from where its rays start (terminator offset)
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
  // Stop short of an area light's surface so the light itself does not occlude.
  shadow.tmax = std::isfinite(ls->dist) ? ls->dist * (1 - 1e-4f) : std::numeric_limits<float>::infinity();
  ++rays;
  if (s.accel.occluded(shadow)) return {};
  float pick = 1.0f / float(n);
  float w = ls->delta ? 1.0f : strategy_weight(s.strategy, true, ls->pdf * pick, lobe.pdf(wo_local, wi_local));
  return f * ls->Li * (std::abs(wi_local.z) * w / (ls->pdf * pick));
}

}  // namespace dermis
