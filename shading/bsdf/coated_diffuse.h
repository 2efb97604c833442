#pragma once
/// Coated diffuse: a rough dielectric coat (GGX) over a Lambertian base.
///
/// Model, in the local frame with mu = cos(theta), eta the coat's relative index, a the
/// base albedo (per channel), h the half vector of wo and wi:
///
///   f(wo, wi) = F(wo.h) D(h) G2(wo, wi) / (4 mu_o mu_i)                       (coat)
///             + Tbar(mu_o) Tbar(mu_i) a / (pi (eta^2 (1 - a) + a K))            (base)
///
///  - coat: GGX reflection with the exact dielectric Fresnel term and the height-correlated
///    Smith G2 (Walter et al. 2007; Heitz 2014), sampled by visible normals (Heitz 2018);
///  - Tbar(mu) = 1 - Fbar(mu), where Fbar is the Fresnel reflectance averaged over the
///    microfacets visible from mu (coat_table.h): the fraction of light the rough coat lets
///    through on the way in and, by reciprocity, on the way out;
///  - K = int_0^1 Tbar(mu) 2 mu dmu, the coat's transmittance for diffuse light from
///    outside. Light diffused by the base meets the coat from inside, where (by the
///    reciprocity of the interface) the fraction that escapes is K / eta^2 and the rest
///    returns to the base; summing those inner bounces gives the denominator, as in the
///    smooth-coat model of A. Weidlich and A. Wilkie, "Arbitrarily Layered Micro-Facet
///    Surfaces", GRAPHITE 2007, and of Mitsuba's "plastic" BSDF (the 1/eta^2 radiance
///    compression and the 1 / (1 - a Fdr_internal) series), generalised here to a rough
///    coat by replacing the smooth Fresnel term with Fbar.
///
/// Energy: for a = 1 the base reflects exactly Tbar(mu_o) of the light arriving from wo
/// (the K's cancel), and the coat reflects at most Fbar(mu_o) (masking only removes
/// light: G2 <= G1), so the directional albedo is <= Fbar + Tbar = 1 at every angle. The
/// light that GGX single scattering loses to masking is not given back (no multiple
/// scattering compensation): rough coats are slightly darker than a real layer (about 3 %
/// at roughness 0.7, 8 % at roughness 1, at normal incidence and eta 1.5). Not modelled:
/// absorption or thickness of the coat, the refraction blur of the base seen through a
/// rough coat. Symmetric in wo and wi (reciprocal).
///
/// Nearly index-matched coats (1 < eta < CoatTable::kEtaMin = 1.05, where the table cannot
/// resolve the grazing Fresnel band) fade linearly into the bare base:
/// f = s f_coated(eta = 1.05) + (1 - s) a / pi with s = (eta - 1) / 0.05. A convex
/// combination of two reciprocal, energy-bounded BSDFs is both; the look is continuous from
/// plain diffuse at eta = 1 (where such a coat is invisible anyway: F0 < 6e-4).
///
/// Sampling: the coat lobe is chosen with probability Fbar(mu_o) / (Fbar(mu_o) +
/// Tbar(mu_o) A) with A the base's mean albedo through the coat, else the cosine-weighted
/// base; pdf() is the mixture of both lobes' densities, so sample() and pdf() agree for MIS.

#include <optional>

#include "shading/bsdf/bsdf_sample.h"
#include "shading/bsdf/coat_table.h"
#include "shading/bsdf/dielectric_coat.h"
#include "shading/bsdf/microfacet.h"

namespace dermis {

class CoatedDiffuse {
 public:
  /// `albedo` clamped to [0, 1] per channel; `roughness` in [0, 1] (clamped; alpha =
  /// roughness^2, at least GgxDistribution::kMinAlpha); `ior` the coat's index relative to
  /// the outside, clamped to [1, CoatTable::kEtaMax] = [1, 3] (faded below 1.05, above).
  CoatedDiffuse(Rgb albedo, float roughness, float ior);

  Rgb albedo() const { return albedo_; }
  /// The index the coat's terms use (at least CoatTable::kEtaMin).
  float eta() const { return coat_.eta(); }
  /// Weight s of the coated layer against the bare base (1 unless eta < kEtaMin).
  float coat_weight() const { return coat_.weight(); }
  const GgxDistribution& distribution() const { return coat_.distribution(); }

  /// f(wo, wi) without the cosine; zero unless both directions are above the surface.
  Rgb eval(Vec3 wo, Vec3 wi) const { return Rgb(eval_coat(wo, wi)) + eval_base(wo, wi); }
  /// The coat's specular reflection term alone (grey), including the weight s.
  float eval_coat(Vec3 wo, Vec3 wi) const { return coat_.eval(wo, wi); }
  /// The diffuse terms alone: the base through the coat, and the faded bare base.
  Rgb eval_base(Vec3 wo, Vec3 wi) const;
  /// Solid-angle density of sample().
  float pdf(Vec3 wo, Vec3 wi) const;
  /// A direction from the lobe mixture; nullopt when wo is below the surface or the coat
  /// lobe mirrors it below the horizon (that mass is missing from pdf() too). u.x picks the
  /// lobe (the coat below coat_probability) and is reused, rescaled, for the lobe's own
  /// sample, mirrored (1 - x) for the diffuse lobe: nested, the lobe choice is stratified
  /// with the direction by a low-discrepancy pair instead of by a number of its own.
  std::optional<BsdfSample> sample(Vec3 wo, Vec2 u) const;

  /// Probability of choosing the coat lobe (rather than cosine sampling) for outgoing
  /// cosine `mu_o`.
  float coat_probability(float mu_o) const;
  /// Fbar(mu): fraction reflected by the coat's visible microfacets.
  float coat_reflectance(float mu) const { return coat_.fbar(mu); }
  /// The coat itself.
  const DielectricCoat& coat() const { return coat_; }

 private:
  float pdf_mixture(Vec3 wo, Vec3 wi, float p_coat) const;

  Rgb albedo_;
  DielectricCoat coat_;
  Rgb base_scale_;         // s a / (pi (eta^2 (1 - a) + a K)), per channel
  Rgb bare_base_;          // (1 - s) a / pi
  float base_albedo_avg_;  // mean over channels of a K / (eta^2 (1 - a) + a K): the base's albedo per unit Tbar(mu_o)
};

}  // namespace dermis
