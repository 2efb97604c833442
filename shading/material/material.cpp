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
  const FloatInput* rough = coat_roughness_input();
  const Texture* inputs[3] = {albedo.texture.get(), bump.texture.get(), rough ? rough->texture.get() : nullptr};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) joins_[i][j] = i != j && inputs[i] && inputs[j] && inputs[i]->joins(*inputs[j]);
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

namespace {

/// The step of the bump's forward differences: half the footprint (pbrt-v4's BumpMap uses
/// the same spacing).
Vec2 bump_step(const ShadingPoint& sp) {
  float du = 0.5f * (std::abs(sp.duvdx.x) + std::abs(sp.duvdy.x));
  float dv = 0.5f * (std::abs(sp.duvdx.y) + std::abs(sp.duvdy.y));
  // why: a zero footprint (or an exactly aligned one) would divide by zero.
  return {std::max(du, 1.0f / 2048), std::max(dv, 1.0f / 2048)};
}

}  // namespace

Vec3 Material::shading_normal(const ShadingPoint& sp) const {
  if (!has_bump() || !sp.has_uv_derivatives) return sp.ns;
  Vec2 grad;
  bump.eval_gradient(sp.texture(), bump_step(sp), grad);
  return bumped_normal(sp, grad);
}

Vec3 Material::bumped_normal(const ShadingPoint& sp, Vec2 grad) const {
  const float dhdu = bump_scale * grad.x, dhdv = bump_scale * grad.y;
  Vec3 n = cross(sp.dpdu + sp.ns * dhdu, sp.dpdv + sp.ns * dhdv);
  float l = length(n);
  if (!(l > 0) || !std::isfinite(l)) return sp.ns;
  n = n / l;
  // The UVs may be mirrored or the normal turned to the viewer: the bumped normal belongs to
  // the side of the shading normal (the same displacement seen from either parametrisation).
  return dot(n, sp.ns) < 0 ? -n : n;
}

const FloatInput* Material::coat_roughness_input() const {
  if (kind == MaterialKind::coated_diffuse) return &roughness;
  if (kind == MaterialKind::subsurface && subsurface.coat) return &subsurface.coat_roughness;
  return nullptr;
}

Material::PointInputs Material::inputs_at(const ShadingPoint& sp, unsigned which) const {
  const FloatInput* rough = coat_roughness_input();
  PointInputs in{albedo.value, sp.ns, rough ? rough->value : 0.0f};
  const TextureContext ctx = sp.texture();
  float a[3] = {0, 0, 0}, h = 0, r = 0;
  Vec2 grad{0, 0};
  TextureRequest req[3];
  int slot[3];
  int n = 0;
  if ((which & kAlbedo) && albedo.texture) slot[n] = 0, req[n++] = {albedo.texture.get(), 3, a, nullptr, {}};
  const bool bumped = (which & kNormal) && has_bump() && sp.has_uv_derivatives;
  if (bumped) slot[n] = 1, req[n++] = {bump.texture.get(), 1, &h, &grad, bump_step(sp)};
  if ((which & kRoughness) && rough && rough->texture) slot[n] = 2, req[n++] = {rough->texture.get(), 1, &r, nullptr, {}};
  bool all = n > 1;  // the common case: every texture joins the first (one call, no copies)
  for (int j = 1; j < n; ++j) all = all && joins_[slot[0]][slot[j]];
  if (all) {
    req[0].texture->lookup_joint(ctx, req, n);
  } else {
    bool done[3] = {false, false, false};
    for (int i = 0; i < n; ++i) {
      if (done[i]) continue;
      TextureRequest group[3];
      int k = 0;
      group[k++] = req[i];
      for (int j = i + 1; j < n; ++j)
        if (!done[j] && joins_[slot[i]][slot[j]]) group[k++] = req[j], done[j] = true;
      if (k == 1)
        Texture::lookup_one(ctx, group[0]);
      else
        group[0].texture->lookup_joint(ctx, group, k);
    }
  }
  if ((which & kAlbedo) && albedo.texture) in.albedo = Rgb(a[0], a[1], a[2]);
  in.albedo = clamp_albedo(in.albedo);
  if (bumped) in.normal = bumped_normal(sp, grad);
  if ((which & kRoughness) && rough && rough->texture) in.roughness = r;
  in.roughness = std::clamp(in.roughness, 0.0f, 1.0f);
  return in;
}

Bsdf Material::bsdf(const TextureContext& ctx) const { return bsdf(ctx, albedo_at(ctx)); }

Bsdf Material::bsdf(const PointInputs& in) const {
  if (kind == MaterialKind::coated_diffuse) return Bsdf::coated_diffuse(in.albedo, in.roughness, ior);
  return Bsdf::diffuse(in.albedo);
}

Bsdf Material::bsdf(const TextureContext& ctx, Rgb a) const {
  const float r = kind == MaterialKind::coated_diffuse ? std::clamp(roughness.eval(ctx), 0.0f, 1.0f) : 0.0f;
  return bsdf(PointInputs{a, Vec3{}, r});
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

std::optional<DielectricCoat> Material::subsurface_coat_at(float roughness) const {
  if (kind != MaterialKind::subsurface || !subsurface.coat) return std::nullopt;
  return DielectricCoat(std::clamp(roughness, 0.0f, 1.0f), ior);
}

std::optional<DielectricCoat> Material::subsurface_coat(const TextureContext& ctx) const {
  if (kind != MaterialKind::subsurface || !subsurface.coat) return std::nullopt;
  return subsurface_coat_at(subsurface.coat_roughness.eval(ctx));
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
