#include "shading/bsdf/bsdf.h"

#include <cmath>

namespace dermis {

Bsdf Bsdf::diffuse(Rgb albedo) { return Bsdf(Lambert(albedo)); }

Bsdf Bsdf::coated_diffuse(Rgb albedo, float roughness, float ior) {
  // why: an index-matched coat has no interface (its fade weight is ~0): skip the coat's
  // work. Continuous with the faded coat just above.
  if (!(std::abs(ior - 1.0f) > 1e-4f)) return diffuse(albedo);
  return Bsdf(CoatedDiffuse(albedo, roughness, ior));
}

Rgb Bsdf::eval(Vec3 wo, Vec3 wi) const {
  return std::visit([&](const auto& l) { return l.eval(wo, wi); }, lobes_);
}

float Bsdf::pdf(Vec3 wo, Vec3 wi) const {
  return std::visit([&](const auto& l) { return l.pdf(wo, wi); }, lobes_);
}

std::optional<BsdfSample> Bsdf::sample(Vec3 wo, Vec2 u) const {
  if (const auto* l = std::get_if<Lambert>(&lobes_)) return l->sample(wo, u);
  return std::get<CoatedDiffuse>(lobes_).sample(wo, u);
}

Rgb Bsdf::albedo() const {
  return std::visit([](const auto& l) { return l.albedo(); }, lobes_);
}

}  // namespace dermis
