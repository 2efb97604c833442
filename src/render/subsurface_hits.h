#pragma once
/// What the subsurface estimators hand to the shared shading of the integrator
/// (src/render/subsurface.cpp): the entry points found around a shading point, each with
/// its own shading point and material and the weight of its estimate. The disk-probe
/// estimator (subsurface.cpp) and the area-sampling reference (subsurface_reference.h)
/// both produce this list; boundary terms, albedo blend, bump, next-event estimation and
/// the path's continuation are then the same code for both.

#include <algorithm>
#include <vector>

#include "shading/material/material.h"
#include "src/core/frame.h"
#include "src/core/vec.h"

namespace dermis {

struct RenderScene;

/// One probe hit: its shading point (its own object), its material and the weight
/// A(xo, xi) R(r) / pdf of the estimate.
struct ProbeHit {
  ShadingPoint sp;
  const Material* material;
  Rgb weight;
  /// The weight of the path's continuation from this hit: `weight` itself, except with
  /// `each` channels, where `weight` holds the probe's own channel alone (for the hit's light
  /// sample) and this every channel by the multi-sample weight over the channels' probes
  /// (probe_all_channels_weight).
  Rgb continuation;
  /// Which digitally shifted copy of the light pairs its next-event estimate takes (0: the
  /// plain pairs): the probe's index among the sample's probes times kHitStreams plus the
  /// hit's index along that probe, so that "the first hit of the normal probe" takes the
  /// same copy in every sample of a pixel whatever the other probes found (a copy indexed by
  /// the hit's place in the whole list would change from sample to sample and lose its
  /// stratification).
  uint32_t stream = 0;
  static constexpr uint32_t kHitStreams = 64;
  /// With every hit shaded (ProbeHits::all): its bumped normal (Material::shading_normal)
  /// and coat roughness, looked up with its albedo (add_entry); else looked up when needed.
  bool exit_known = false;
  Vec3 exit_normal;
  float exit_roughness = 0;
};

/// What every probe of one shading point shares.
struct ProbeContext {
  const RenderScene& s;
  const Material& m;  ///< xo's material: profile, radius, options
  const ShadingPoint& xo;
  Frame frame;         ///< xo's smooth-normal frame: the probe disks' axes
  RgbProfile profile;  ///< at xo
  Rgb albedo;          ///< A(xo)
  float cone_width;    ///< xo's footprint, for the hits' texture lookups
  ProbeOptions options;  ///< the material's, with p_n resolved at xo (normal_probability_at)
  /// The part [u1_lo, 1) of the first probe pair's x that the probes take (rescaled to
  /// [0, 1): first_probe_x); below it the path took the coat's branch (scatter_subsurface).
  float u1_lo = 0;
  /// The probes' sampling profile: `profile`, or `truncated` when the set's surfaces are
  /// all nearer xo than its Rmax (RgbProfile::truncated). Hits are weighed with its
  /// densities and evaluated with `profile`.
  const RgbProfile* sampling = nullptr;
  RgbProfile truncated;
};

/// The first probe pair's x as the probes (or the reference estimator) use it: the part
/// above c.u1_lo rescaled to [0, 1).
inline float first_probe_x(const ProbeContext& c, float x) {
  return c.u1_lo > 0 ? std::min((x - c.u1_lo) / (1 - c.u1_lo), kOneMinusEpsilon) : x;
}

/// Appends the entry point `sp` (material `mi`, at distance r from xo) found with
/// `inv_density`, the factor that turns the integrand into its estimate (1 / pdf and MIS
/// weight), to `out` with weight A(xo, xi) R(r) inv_density: the one definition of a hit's
/// weight for both estimators. Nothing is appended when that weight is zero or not finite.
/// A(xi) is looked up through the hit's own (coarse) texture context, and not at all when
/// xo's albedo_blur is 0 (the blend then ignores it).
/// `channel` >= 0 (the probes of `each` channels): `weight` estimates that channel alone (the
/// others 0) and `continuation` every channel with `continuation_inv_density` instead.
void add_entry(const ProbeContext& c, const ShadingPoint& sp, const Material& mi, float r, float inv_density,
               uint32_t stream, std::vector<ProbeHit>& out, int channel = -1, float continuation_inv_density = 0);

}  // namespace dermis
