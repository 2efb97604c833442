#include "shading/bsdf/coated_diffuse.h"

#include <algorithm>
#include <cmath>

#include "shading/bsdf/fresnel.h"
#include "shading/bsdf/lambert.h"
#include "src/core/sampling.h"

namespace dermis {

CoatedDiffuse::CoatedDiffuse(Rgb albedo, float roughness, float ior)
    : albedo_(clamp_albedo(albedo)), coat_(roughness, ior), bare_base_(albedo_ * ((1 - coat_.weight()) * kInvPi)) {
  const float coat_weight_ = coat_.weight();
  float eta2 = coat_.eta() * coat_.eta();
  float K = coat_.diffuse_transmittance();
  float avg = 0;
  for (int c = 0; c < 3; ++c) {
    float a = albedo_[c];
    // why no division guard: eta^2 (1 - a) + a K >= min(eta^2, K), and K > 0.5 for every
    // allowed roughness and eta (checked in coat_table_test), so it is never small.
    float through = a / (eta2 * (1 - a) + a * K);
    base_scale_[c] = coat_weight_ * through * kInvPi;
    avg += through * K;
  }
  base_albedo_avg_ = avg / 3;
}

Rgb CoatedDiffuse::eval_base(Vec3 wo, Vec3 wi) const {
  if (!(wo.z > 0 && wi.z > 0)) return {};
  float t = (1 - coat_.fbar(wo.z)) * (1 - coat_.fbar(wi.z));
  return base_scale_ * t + bare_base_;
}

float CoatedDiffuse::coat_probability(float mu_o) const {
  // Within the coated layer, in proportion to the lobes' albedos; the faded bare base is
  // cosine-sampled like the base under the coat.
  float r = coat_.fbar(mu_o);
  float sum = r + (1 - r) * base_albedo_avg_;
  return coat_.weight() * (sum > 0 ? r / sum : 1.0f);
}

float CoatedDiffuse::pdf_mixture(Vec3 wo, Vec3 wi, float p_coat) const {
  return p_coat * coat_.pdf(wo, wi) + (1 - p_coat) * cosine_hemisphere_pdf(wi.z);
}

float CoatedDiffuse::pdf(Vec3 wo, Vec3 wi) const {
  if (!(wo.z > 0 && wi.z > 0)) return 0.0f;
  return pdf_mixture(wo, wi, coat_probability(wo.z));
}

std::optional<BsdfSample> CoatedDiffuse::sample(Vec3 wo, Vec2 u) const {
  if (!(wo.z > 0)) return std::nullopt;
  float p_coat = coat_probability(wo.z);
  // The choice nested in u.x (with a number of its own, the choice and the direction were
  // stratified separately: examples/01_demo's glazed sphere, frame variance at 16 spp
  // -17 %). The diffuse leaf runs backwards, so that the rescaled number meets the coat's
  // at the cut at the same end (bench/cycles/RESULTS.md step 11, the probes' leaves).
  Vec3 wi;
  if (u.x < p_coat) {
    wi = coat_.sample(wo, {std::min(u.x / p_coat, kOneMinusEpsilon), u.y});
  } else {
    const float x = std::min((u.x - p_coat) / (1 - p_coat), kOneMinusEpsilon);
    wi = square_to_cosine_hemisphere({std::min(1 - x, kOneMinusEpsilon), u.y});
  }
  if (!(wi.z > 0)) return std::nullopt;
  float pdf = pdf_mixture(wo, wi, p_coat);
  if (!(pdf > 0)) return std::nullopt;
  return BsdfSample{wi, eval(wo, wi) * (wi.z / pdf), pdf};
}

}  // namespace dermis
