#include "shading/bsdf/dielectric_coat.h"

#include "shading/bsdf/fresnel.h"

namespace dermis {

namespace {
float coat_fade(float ior) {
  float eta = std::isfinite(ior) ? ior : CoatTable::kEtaMin;
  return std::clamp((eta - 1) / (CoatTable::kEtaMin - 1), 0.0f, 1.0f);
}
}  // namespace

DielectricCoat::DielectricCoat(float roughness, float ior)
    : ggx_(GgxDistribution::roughness_to_alpha(roughness)),
      slice_(CoatTable::instance().slice(roughness, ior)),
      weight_(coat_fade(ior)) {}

float DielectricCoat::eval(Vec3 wo, Vec3 wi) const {
  if (!(wo.z > 0 && wi.z > 0)) return 0.0f;
  Vec3 h = half_vector(wo, wi);
  if (!(h.z > 0)) return 0.0f;
  float F = fresnel_dielectric(dot(wo, h), slice_.eta);
  return weight_ * F * ggx_.D(h) * ggx_.G2(wo, wi) / (4 * wo.z * wi.z);
}

Vec3 DielectricCoat::sample(Vec3 wo, Vec2 u) const { return reflect(wo, ggx_.sample_visible(wo, u)); }

}  // namespace dermis
