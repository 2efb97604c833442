#include "shading/material/material.h"

#include <algorithm>
#include <cmath>

#include "shading/bsdf/lambert.h"

namespace dermis {

namespace {

// why: a channel inactive at xo could still get light from a probe hit's albedo with b = 1;
// a tiny shape albedo keeps it sampled without changing the profile's shape measurably.
constexpr float kActiveAlbedo = 1e-4f;

Rgb shape_albedo(Rgb a, float blur) {
  if (blur < 1) return a;
  return {std::max(a.r, kActiveAlbedo), std::max(a.g, kActiveAlbedo), std::max(a.b, kActiveAlbedo)};
}

float blend(float a, float b, float t) {
  if (t <= 0) return a;
  if (t >= 1) return b;
  if (!(a > 0) || !(b > 0)) return 0;
  // why: the default blur; two square roots cost a fraction of two powers (per probe hit
  // and channel).
  if (t == 0.5f) return std::sqrt(a) * std::sqrt(b);
  return std::pow(a, 1 - t) * std::pow(b, t);
}

}  // namespace

void Material::finalize() {
  constant_profile_.reset();
  constant_exit_norm_ = 0;
  exit_integral_at_nodes_.clear();
  if (kind == MaterialKind::subsurface && subsurface.coat) {
    if (subsurface.coat_roughness.is_constant()) {
      constant_exit_norm_ = coat_exit_normalization_exact(subsurface_coat({}));
    } else {
      // why at the nodes: the coat's transmittance is interpolated linearly in roughness
      // between the coat table's nodes (CoatTable::roughness_cell) with weights that do not
      // depend on mu, so the quadrature over mu (coat_exit_integral), a fixed weighted sum of
      // it, is linear in roughness between two nodes too. Its values at the nodes
      // interpolated the same way are the quadrature at any roughness (to float rounding),
      // without its 64 evaluations at every probe hit: those made a painted coat roughness
      // cost 1.7x the render time of examples/06_painted_head.
      for (int k = 0; k < CoatTable::kRoughnessCount; ++k)
        exit_integral_at_nodes_.push_back(float(coat_exit_integral(DielectricCoat(CoatTable::roughness_node(k), ior))));
    }
  }
  if (kind == MaterialKind::subsurface && albedo.is_constant() && subsurface.scale.is_constant()) {
    constant_profile_ =
        subsurface.profile.build(shape_albedo(clamp_albedo(albedo.value), subsurface.albedo_blur), subsurface.scale.value);
    set_channel_weights(*constant_profile_);
    constant_r75_ = profile_r75(*constant_profile_);
  }
}

float Material::profile_r75_of(const RgbProfile& profile) const {
  return constant_profile_ ? constant_r75_ : profile_r75(profile);
}

Rgb Material::albedo_at(const TextureContext& ctx) const { return clamp_albedo(albedo.eval(ctx)); }

Vec3 Material::shading_normal(const ShadingPoint& sp) const {
  if (!has_bump() || !sp.has_uv_derivatives) return sp.ns;
  // Forward differences over half the footprint (pbrt-v4's BumpMap uses the same spacing).
  float du = 0.5f * (std::abs(sp.duvdx.x) + std::abs(sp.duvdy.x));
  float dv = 0.5f * (std::abs(sp.duvdx.y) + std::abs(sp.duvdy.y));
  // why: a zero footprint (or an exactly aligned one) would divide by zero.
  du = std::max(du, 1.0f / 2048);
  dv = std::max(dv, 1.0f / 2048);
  Vec2 grad;
  bump.eval_gradient(sp.texture(), {du, dv}, grad);
  const float dhdu = bump_scale * grad.x, dhdv = bump_scale * grad.y;
  Vec3 n = cross(sp.dpdu + sp.ns * dhdu, sp.dpdv + sp.ns * dhdv);
  float l = length(n);
  if (!(l > 0) || !std::isfinite(l)) return sp.ns;
  n = n / l;
  // The UVs may be mirrored or the normal turned to the viewer: the bumped normal belongs to
  // the side of the shading normal (the same displacement seen from either parametrisation).
  return dot(n, sp.ns) < 0 ? -n : n;
}

Bsdf Material::bsdf(const TextureContext& ctx) const { return bsdf(ctx, albedo_at(ctx)); }

Bsdf Material::bsdf(const TextureContext& ctx, Rgb a) const {
  if (kind == MaterialKind::coated_diffuse)
    return Bsdf::coated_diffuse(a, std::clamp(roughness.eval(ctx), 0.0f, 1.0f), ior);
  return Bsdf::diffuse(a);
}

RgbProfile Material::profile_at(const TextureContext& ctx, Rgb a) const {
  if (constant_profile_) return *constant_profile_;
  float s = subsurface.scale.eval(ctx);
  // why: a painted scale of 0 (or a negative texel) would make a degenerate profile.
  s = std::isfinite(s) && s > 1e-6f ? s : 1e-6f;
  RgbProfile p = subsurface.profile.build(shape_albedo(a, subsurface.albedo_blur), s);
  set_channel_weights(p);
  return p;
}

void Material::set_channel_weights(RgbProfile& profile) const {
  if (subsurface.options.channel_weights == ChannelWeights::spread && subsurface.options.channels == ProbeChannels::mis)
    profile.channel_weight = spread_channel_weights(profile);
}

std::optional<DielectricCoat> Material::subsurface_coat(const TextureContext& ctx) const {
  if (kind != MaterialKind::subsurface || !subsurface.coat) return std::nullopt;
  return DielectricCoat(std::clamp(subsurface.coat_roughness.eval(ctx), 0.0f, 1.0f), ior);
}

float Material::coat_exit_normalization(const std::optional<DielectricCoat>& coat) const {
  if (!coat) return 1;
  if (constant_exit_norm_ > 0) return constant_exit_norm_;
  if (!exit_integral_at_nodes_.empty()) {
    const CoatTable::RoughnessCell cell = coat->roughness_cell();
    const float k_prime = (1 - cell.t) * exit_integral_at_nodes_[size_t(cell.k)] +
                          cell.t * exit_integral_at_nodes_[size_t(cell.k) + 1];
    return k_prime > 0 ? 1 / k_prime : 1.0f;
  }
  return coat_exit_normalization_exact(coat);
}

float Material::coat_exit_normalization_exact(const std::optional<DielectricCoat>& coat) const {
  if (!coat) return 1;
  const double k_prime = coat_exit_integral(*coat);
  return k_prime > 0 ? float(1 / k_prime) : 1.0f;
}

double Material::coat_exit_integral(const DielectricCoat& coat) const {
  // Midpoint rule in mu^2 (uniform in cosine-weighted solid angle): smooth integrand.
  constexpr int kN = 64;
  double sum = 0;
  for (int k = 0; k < kN; ++k) {
    float mu = std::sqrt((float(k) + 0.5f) / kN);
    sum += double(subsurface.boundary.eval(mu)) * coat.transmittance(mu);
  }
  return sum / kN;
}

Rgb Material::blended_albedo(Rgb a_o, Rgb a_i) const {
  float b = subsurface.albedo_blur;
  return {blend(a_o.r, a_i.r, b), blend(a_o.g, a_i.g, b), blend(a_o.b, a_i.b, b)};
}

}  // namespace dermis
