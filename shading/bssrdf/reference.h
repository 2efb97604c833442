#pragma once
/// The reference estimator of the subsurface integral: a validation tool, slow and simple,
/// that shares nothing with disk probing (A. King, C. Kulla, A. Conty, M. Fajardo, "BSSRDF
/// Importance Sampling", SIGGRAPH 2013) except the BSSRDF it integrates, so that images made
/// by probes can be checked against it on any shape.
///
/// At a shading point xo the subsurface integral of one channel is
///   I = integral over S of A(xo, xi) R(|xo - xi|) L(xi) dA(xi),
/// S being the surfaces of xo's subsurface set inside the sphere of radius Rmax around xo
/// (RgbProfile::rmax(), the region the probes cover) at the ray's time, L the light leaving
/// through the exit lobe at xi. The reference draws N points xi_k from the area density
///   p(x) = (a_j g_j / sum_i a_i g_i) q_j(x)   for x on triangle j,
/// over the triangles i of the set that come within Rmax of xo (area a_i at the ray's time):
/// triangle j is chosen with probability a_j g_j / sum_i a_i g_i, then a point on it with
/// the density q_j, and I ~ (1/N) sum_k A R L / p(xi_k). Any g_i > 0 and any q_j positive
/// on the triangle give an unbiased estimate (g = 1 is plain area sampling; points of a
/// chosen triangle outside the sphere contribute 0). The default g_i is
/// ReferenceTriangleWeight: the profile's largest value on the triangle, which puts the
/// samples where R is large without changing what is estimated. q_j is uniform, 1 / a_j,
/// except on the triangles that touch xo, where Burley's profile peaks as 1 / r and uniform
/// sampling has an infinite (logarithmically divergent) variance: there q_j is the even
/// mixture of 1 / a_j and a polar density 1 / (2 pi R_d rho) around the foot of xo's
/// perpendicular on the triangle's plane (rho the distance from that foot, R_d that of the
/// farthest corner; polar points outside the triangle contribute 0), which bounds R / p
/// (src/render/subsurface_reference.cpp).

#include "shading/bssrdf/profile.h"

namespace dermis {

/// How the integrator estimates the subsurface integral: disk probes (the renderer's
/// estimator) or the area-sampling reference above (validation only: orders of magnitude
/// slower for the same noise).
enum class SubsurfaceEstimator { probe, reference };

/// Default number of reference samples per shading point.
inline constexpr int kDefaultReferenceSamples = 16;
/// Most reference samples per shading point (the shot format's bound).
inline constexpr int kMaxReferenceSamples = 65536;

/// The fraction of a lobe's radius below which the triangle weight stops growing: about a
/// tenth of a Burley shape length d (Rmax is about 20 d), where Burley's profile equals its
/// root mean square over a triangle of a few d^2 around its singularity (the piecewise-
/// constant density of least variance follows that RMS); Gaussians and cubics are flat there.
inline constexpr float kReferenceNearClamp = 0.005f;

/// The weight g of a triangle whose nearest point lies at `distance` from xo:
///   g(distance) = G(k delta), k = floor(distance / delta), delta = Rmax / 64,
///   G(r) = sum over the active channels c of channels[c].eval(max(r, e_c)) (1/length^2),
/// with e_c = kReferenceNearClamp times the channel's smallest lobe radius. Every lobe kind
/// is non-increasing in r, so g bounds G on the triangle (G tabulated at the bins' near
/// edges: a few evaluations per shading point instead of one per triangle). Why the clamp:
/// Burley's 1/r singularity would otherwise send nearly every sample to the triangle under
/// xo. 0 beyond Rmax.
class ReferenceTriangleWeight {
 public:
  explicit ReferenceTriangleWeight(const RgbProfile& profile);
  float operator()(float distance) const;

 private:
  static constexpr int kBins = 64;
  float delta_ = 0;
  float table_[kBins] = {};
};

}  // namespace dermis
