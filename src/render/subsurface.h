#pragma once
/// The subsurface material in the integrator: probes sampled by shading/bssrdf (King,
/// Kulla, Conty, Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013) and traced here, at
/// the camera ray's time, against the probe scene of the shading point's subsurface set
/// only; every hit found along the probe is weighted by the MIS density of all strategies
/// (axes, channels, lobes) and lit by next-event estimation (or one hit chosen by a
/// reservoir), and the path goes on from one hit chosen in proportion to its weight.
///
/// BSSRDF between the shading point xo (where the camera path meets the surface) and a
/// probe hit xi (where light enters the material):
///   S = (1/pi) B_o(cos theta_o) A(xo, xi) R_o(|xo - xi|) B_i(cos theta_i)
/// with R_o the normalized profile shape of xo's material (its radius and scale at xo), A
/// the albedo blended between the two ends (Material::blended_albedo; xi's own material
/// and UVs), and B the boundary terms (shading/bssrdf/fresnel_boundary.h) against the
/// BUMPED shading normal at each end, xi's with xi's own material. The probe disk is laid
/// in the frame of xo's SMOOTH normal: the probe densities are those of the geometric
/// surface, which a bump does not move; the bump changes only the directional terms. An
/// optional GGX dielectric coat's specular reflection is chosen with probability
/// F(cos theta_o).

#include <optional>

#include "shading/material/material.h"
#include "src/core/frame.h"
#include "src/render/sampler_dims.h"

namespace dermis {

struct RenderScene;

/// What one scattering event at a surface produced.
struct Scatter {
  Rgb direct;               ///< next-event estimate (not yet multiplied by the path throughput)
  bool next = false;        ///< the path continues
  Vec3 p, ng, wi;           ///< from point p (geometric normal ng) along wi
  Vec3 n_light;             ///< normal with which next-event estimation chose its light at p
  Rgb weight;               ///< throughput multiplier f cos / pdf (and the probe weights)
  float pdf = 0;            ///< solid-angle pdf of wi (for MIS of emission found next)
  /// Emission found next counts this times its MIS weight: below 1 where `direct` already
  /// holds the BSDF strategy's estimate on the other branches (a subsurface entry's coat).
  float emission_scale = 1;
  bool subsurface = false;  ///< the event went through the subsurface (for the sss AOV)
  /// The part of `direct` reflected at the surface, not through the medium (a coat's light
  /// samples, taken on both branches): left out of the sss AOV.
  Rgb surface_direct;
};

/// The farthest any surface of m's subsurface set can be from xo at any time: the distance
/// to the farthest corner of the set's bounds (Accel::probe_set_bounds), with a margin for
/// float rounding; infinity for a set without bounds. The probes draw their radii within it
/// (RgbProfile::truncated, when it is less than the profile's Rmax).
float probe_reach(const RenderScene& s, const Material& m, Vec3 xo);

/// Scatter at a subsurface material's shading point xo, whose albedo and coat roughness are
/// `in` (m.inputs_at, looked up once by the caller). `frame` is the (bumped) shading
/// frame at xo and `wo_local` the outgoing direction in it; `cone_width` is the pixel
/// footprint's width at xo (the probe hits' texture filter).
Scatter scatter_subsurface(const RenderScene& s, const Material& m, const ShadingPoint& xo,
                           const Material::PointInputs& in, const Frame& frame, Vec3 wo_local, float cone_width, BounceSampler& bs, uint64_t& rays);

}  // namespace dermis
