#pragma once
/// A rough dielectric coat on top of another material: its specular reflection (GGX with
/// the exact dielectric Fresnel term and the height-correlated Smith G2, sampled by visible
/// normals; Walter et al. 2007, Heitz 2014 and 2018) and the fraction it lets through,
/// T(mu) = 1 - s Fbar(mu), with Fbar the Fresnel reflectance averaged over the microfacets
/// visible from mu (coat_table.h). Shared by the coated-diffuse BSDF and the coated
/// subsurface material.
///
/// Nearly index-matched coats (1 < eta < CoatTable::kEtaMin) fade out with the weight
/// s = (eta - 1) / (kEtaMin - 1): the reflection is scaled by s and the transmission is
/// 1 - s Fbar (an invisible coat transmits everything).

#include "shading/bsdf/coat_table.h"
#include "shading/bsdf/microfacet.h"

namespace dermis {

class DielectricCoat {
 public:
  /// `roughness` in [0, 1] (clamped; alpha = roughness^2), `ior` relative to the outside,
  /// clamped to [1, CoatTable::kEtaMax].
  DielectricCoat(float roughness, float ior);

  /// Where its roughness falls among the coat table's roughness nodes.
  CoatTable::RoughnessCell roughness_cell() const { return slice_.cell; }
  /// The index the coat's terms use (at least CoatTable::kEtaMin).
  float eta() const { return slice_.eta; }
  /// The fade weight s (1 unless the index is below CoatTable::kEtaMin).
  float weight() const { return weight_; }
  const GgxDistribution& distribution() const { return ggx_; }

  /// s F(wo.h) D(h) G2(wo, wi) / (4 mu_o mu_i): the reflection's BSDF value (no cosine);
  /// 0 unless both directions are above the surface.
  float eval(Vec3 wo, Vec3 wi) const;
  /// Solid-angle density of sample().
  float pdf(Vec3 wo, Vec3 wi) const { return ggx_.reflection_pdf(wo, wi); }
  /// A reflected direction by visible normals (it may fall below the horizon: the caller
  /// rejects it, and that mass is missing from pdf() too).
  Vec3 sample(Vec3 wo, Vec2 u) const;
  /// s Fbar(mu): the fraction of light from cosine mu that the coat reflects (at most; masking
  /// loses some of it).
  float reflectance(float mu) const { return weight_ * slice_.fbar(mu); }
  /// 1 - s Fbar(mu): the fraction it transmits, on the way in and (reciprocally) out.
  float transmittance(float mu) const { return 1 - reflectance(mu); }
  /// Fbar itself (no fade), for the coated-diffuse model's inner terms.
  float fbar(float mu) const { return slice_.fbar(mu); }
  /// K = int_0^1 (1 - Fbar(mu)) 2 mu dmu (no fade): the coat's transmittance for diffuse light.
  float diffuse_transmittance() const { return slice_.transmittance_avg; }

 private:
  GgxDistribution ggx_;
  CoatTable::Slice slice_;
  float weight_;
};

}  // namespace dermis
