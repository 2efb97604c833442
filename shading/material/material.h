#pragma once
/// Render-time materials: built once per shot from the shot file's material descriptions
/// (src/render/materials.cpp does the conversion; src/scene keeps the file types), then
/// evaluated at each shading point into a BSDF, or into the subsurface closure that the
/// probe estimator uses (src/render/subsurface.cpp). Every colour or number an artist can
/// paint is an RgbInput / FloatInput: a constant or a texture.
///
/// Bump mapping (J. F. Blinn, "Simulation of Wrinkled Surfaces", SIGGRAPH 1978): a height
/// field h(u, v) displaces the surface along its shading normal by bump_scale * h (scene
/// units), and the shading normal becomes that of the displaced surface,
/// n' ~ (dpdu + dh/du n) x (dpdv + dh/dv n), with dh/du, dh/dv by forward differences over
/// the pixel's UV footprint (half of it, at least 1/2048 of a UV unit). The geometry does
/// not move: only shading sees the bump.

#include <optional>
#include <string>
#include <vector>

#include "shading/bsdf/bsdf.h"
#include "shading/bsdf/dielectric_coat.h"
#include "shading/bssrdf/fresnel_boundary.h"
#include "shading/bssrdf/probe.h"
#include "shading/bssrdf/profile.h"
#include "shading/bssrdf/reference.h"
#include "shading/material/shading_point.h"
#include "shading/material/texture.h"

namespace dermis {

enum class MaterialKind { diffuse, coated_diffuse, subsurface };

/// Parameters of the subsurface material (the probe estimator of King, Kulla, Conty and
/// Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013).
struct SubsurfaceParams {
  ProfileSpec profile;                                          ///< lobes, radii before `scale`
  FloatInput scale{1.0f, {}};                                   ///< multiplies every radius (scene units)
  SubsurfaceBoundary boundary = SubsurfaceBoundary::lambert();  ///< B at both ends
  ProbeOptions options;
  bool coat = false;                    ///< a GGX dielectric coat on top
  FloatInput coat_roughness{0.3f, {}};  ///< GGX alpha = roughness^2
  int diffuse_depth = 4;                ///< at this bounce and deeper: Lambertian
  /// The albedo of the BSSRDF between a shading point xo and a probe hit xi is
  /// A(xo)^(1 - b) A(xi)^b: b = 0 keeps the texture at xo sharp, b = 1 blurs it by the
  /// profile (the probe hit's own material and UVs). The profile's shape stays normalized,
  /// so a constant albedo renders the same for every b.
  float albedo_blur = 0.5f;
  uint32_t set = 0;  ///< subsurface set: which probe scene the probes are traced against
  /// Disk probes, or the area-sampling reference (shading/bssrdf/reference.h; validation).
  SubsurfaceEstimator estimator = SubsurfaceEstimator::probe;
  int reference_samples = kDefaultReferenceSamples;  ///< reference: entry points per shading point
  /// Switches for tests only, never set from a shot file.
  struct TestSwitches {
    /// Probe estimator: multiply each hit's weight by r / r_disk (3D distance over the
    /// generating probe's disk radius), i.e. drop the r_disk / r factor that converts the
    /// radial densities of the profile and the disk into area densities, as Cycles' disk
    /// BSSRDF does (R(r) / pdf(r_disk), both radial). Biased wherever the surface curves
    /// within the profile's radius: the negative control of the reference tests.
    bool radial_disk_weight = false;
    /// Reference estimator: triangles chosen by area alone (g = 1).
    bool reference_area_only = false;
  } test;
};

struct Material {
  std::string name;
  MaterialKind kind = MaterialKind::diffuse;
  RgbInput albedo{Rgb(0.8f), {}};  ///< diffuse base, or the subsurface albedo
  FloatInput roughness{0.2f, {}};  ///< coated_diffuse: coat roughness (alpha = roughness^2)
  float ior = 1.5f;                ///< coat index (and the subsurface boundary's)
  FloatInput bump{0.0f, {}};       ///< height field (first channel); no texture = no bump
  float bump_scale = 0;            ///< scene units of displacement per unit of height
  SubsurfaceParams subsurface;

  /// Precomputes what does not vary over the surface (the profile when albedo and scale are
  /// constant). Call once after filling the fields.
  void finalize();

  /// What shading reads of a material at one point (inputs_at).
  struct PointInputs {
    Rgb albedo;             ///< albedo_at
    Vec3 normal;            ///< shading_normal
    float roughness = 0;    ///< the coat's roughness in [0, 1] (coat_roughness_input), 0 without a coat
  };
  /// Which of them inputs_at looks up (the others keep their constants: albedo.value, sp.ns).
  static constexpr unsigned kAlbedo = 1, kNormal = 2, kRoughness = 4, kAllInputs = 7;

  bool is_subsurface() const { return kind == MaterialKind::subsurface; }
  /// The roughness input of the material's coat: the subsurface coat's, coated_diffuse's
  /// own, or null (no coat).
  const FloatInput* coat_roughness_input() const;
  /// The inputs `which` at a point, each exactly as albedo_at, shading_normal and
  /// coat_roughness_input()->eval give it, but the painted ones looked up jointly where
  /// their textures allow (Texture::joins: one UDIM tile, MIP level and set of filter
  /// weights for all of them, computed once).
  PointInputs inputs_at(const ShadingPoint& sp, unsigned which) const;
  bool has_bump() const { return bump.texture && bump_scale != 0; }
  /// The albedo at a point, each channel clamped to [0, 1].
  Rgb albedo_at(const TextureContext& ctx) const;
  /// The shading normal at the point: the bumped normal when there is a bump (on the side
  /// of sp.ns), else sp.ns exactly.
  Vec3 shading_normal(const ShadingPoint& sp) const;
  /// The BSDF at the point in its local frame (diffuse or coated; a subsurface material
  /// deep in a path is a Lambertian of its albedo there).
  Bsdf bsdf(const TextureContext& ctx) const;
  /// The same with the albedo at the point already looked up (albedo_at(ctx)).
  Bsdf bsdf(const TextureContext& ctx, Rgb albedo) const;
  /// The same with the albedo and the coat's roughness already looked up (inputs_at).
  Bsdf bsdf(const PointInputs& in) const;
  /// The subsurface profile at a point whose albedo is `albedo` (albedo_at): the cached one
  /// when albedo and scale are constant, else built here (no heap allocation). With
  /// albedo_blur = 1 every channel with a lobe is active, since the probe hits' albedo alone
  /// decides the colour.
  RgbProfile profile_at(const TextureContext& ctx, Rgb albedo) const;
  /// profile_r75 of `profile`, the profile_at of a point: cached with the constant profile.
  float profile_r75_of(const RgbProfile& profile) const;
  /// Sets `profile`'s channel weights from subsurface.options (ChannelWeights).
  void set_channel_weights(RgbProfile& profile) const;
  /// The albedo the subsurface estimator applies between xo (albedo a_o) and a probe hit
  /// (a_i): a_o^(1 - b) a_i^b per channel.
  Rgb blended_albedo(Rgb a_o, Rgb a_i) const;

  /// A subsurface material's coat at a point (none without `coat`): light enters and leaves
  /// the medium through it, T(mu) at each end.
  std::optional<DielectricCoat> subsurface_coat(const TextureContext& ctx) const;
  /// The same at a roughness already looked up (PointInputs::roughness).
  std::optional<DielectricCoat> subsurface_coat_at(float roughness) const;
  /// 1 / (2 int_0^1 B(mu) T(mu) mu dmu) for that coat (1 without one): the exit lobe
  /// B T / pi times this integrates to one over the hemisphere, so a white medium under a
  /// coat returns everything the coat lets in (and the coat reflects the rest). Cached when
  /// the coat's roughness is constant; interpolated from its values at the coat table's
  /// roughness nodes when it is painted (exact: see finalize()).
  float coat_exit_normalization(const std::optional<DielectricCoat>& coat) const;
  /// The same, by the quadrature itself (64 evaluations of the coat's transmittance).
  float coat_exit_normalization_exact(const std::optional<DielectricCoat>& coat) const;

 private:
  /// 2 int_0^1 B(mu) T(mu) mu dmu by a 64-point midpoint rule: the normalization's inverse.
  double coat_exit_integral(const DielectricCoat& coat) const;

  /// The bumped normal from the height's uv gradient (before bump_scale).
  Vec3 bumped_normal(const ShadingPoint& sp, Vec2 grad) const;
  /// joins_[i][j]: input i's texture joins input j's (Texture::joins; 0 albedo, 1 bump,
  /// 2 coat roughness).
  bool joins_[3][3] = {};

  std::optional<RgbProfile> constant_profile_;
  float constant_r75_ = 0;  ///< profile_r75 of constant_profile_
  float constant_exit_norm_ = 0;  ///< cached coat_exit_normalization (0: not cached)
  /// With a painted coat roughness: 2 int B T mu dmu (the normalization's inverse) at each
  /// of the coat table's roughness nodes (empty otherwise).
  std::vector<float> exit_integral_at_nodes_;
};

}  // namespace dermis
