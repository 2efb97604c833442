#pragma once
/// Tabulated microfacet-averaged Fresnel reflectance of a rough (GGX) dielectric interface:
///
///   Fbar(mu; roughness, eta) = int F(wo.m; eta) D_wo(m) dm,   wo = (sqrt(1 - mu^2), 0, mu),
///
/// the fraction of light arriving from wo that the visible microfacets reflect (before
/// masking); 1 - Fbar is the fraction they transmit into the coat. What is tabulated is the
/// difference Fbar - F(mu; eta) from the smooth interface's exact Fresnel term, interpolated
/// linearly in mu and bilinearly in (roughness, eta): the smooth limit is then exact, and
/// the steep grazing rise of F (which interpolation in eta handles badly near eta = 1) is
/// carried by the exact formula rather than by the table. The coated-diffuse BSDF
/// uses it to attenuate its base (see coated_diffuse.h). Because the GGX reflection lobe
/// loses what G2 masks, its directional albedo never exceeds Fbar (G2 <= G1(wo)), which is
/// what bounds the coat's energy.
///
/// References: E. Heitz, "Sampling the GGX Distribution of Visible Normals", JCGT 2018
/// (D_wo and its sampling, used as the quadrature); C. Kulla and A. Conty, "Revisiting
/// Physically Based Shading at Imageworks", SIGGRAPH 2017 course (tabulated directional
/// albedos for energy-aware layering, the idea followed here).

#include <vector>

namespace dermis {

class CoatTable {
 public:
  /// Table resolution. All three axes are quadratic in the node index, dense where Fbar
  /// changes fastest: cos(theta) nodes mu_k = (k / (kMuCount - 1))^2 (grazing); roughness
  /// from sqrt(kMinAlpha) (below which alpha is clamped) to 1, dense near smooth; eta from
  /// kEtaMin to kEtaMax, dense near kEtaMin. The tabulated values carry a conservative bias of
  /// 1e-3 (see coat_table.cpp) so that Fbar never falls below the reflection's albedo.
  static constexpr int kMuCount = 32;
  static constexpr int kRoughnessCount = 17;
  static constexpr int kEtaCount = 17;
  // why not from 1: as eta -> 1 the grazing band where F rises to one narrows without
  // bound (width ~ sqrt(eta^2 - 1) in mu) and no fixed grid interpolates it; below 1.05
  // the coated BSDF fades the coat out instead (coated_diffuse.h).
  static constexpr float kEtaMin = 1.05f;
  static constexpr float kEtaMax = 3.0f;
  /// Points per axis of the quadrature of each node (kQuadrature^2 visible normals).
  static constexpr int kQuadrature = 16;

  /// The process-wide table, built on first use (thread-safe static; about 25 ms).
  static const CoatTable& instance();

  /// Where a roughness falls among the table's roughness nodes: between node `k` and k + 1,
  /// at the fraction `t` of the way in roughness (slice()'s own interpolation weights).
  /// Anything the slice interpolates (Fbar, and any sum of it weighted by fixed numbers) is
  /// therefore linear in roughness between two nodes.
  struct RoughnessCell {
    int k;
    float t;
  };
  static RoughnessCell roughness_cell(float roughness);
  /// The roughness of node k in [0, kRoughnessCount).
  static float roughness_node(int k);
  /// Bilinear interpolation weights in (roughness, eta) for one material, cheap enough to
  /// build per shading point. Fbar is then linear in mu between the nodes.
  struct Slice {
    float eta;             ///< the clamped relative index
    const float* rows[4];  ///< Fbar - F over the mu nodes at the four surrounding (r, eta) nodes
    float weights[4];      ///< bilinear weights, summing to one
    /// int_0^1 (1 - Fbar(mu)) 2 mu dmu of what fbar() returns (exact: the closed-form
    /// hemispherical Fresnel average plus the exact integral of the piecewise-linear
    /// difference): the cosine-weighted hemispherical transmittance of the coat.
    float transmittance_avg;
    RoughnessCell cell;  ///< where its roughness falls among the nodes (roughness_cell)
    /// Interpolated Fbar at cos(theta) = mu (clamped to [0, 1]).
    float fbar(float mu) const;
  };
  /// Slice for `roughness` (clamped to [0, 1]) and relative index `eta` (clamped to
  /// [kEtaMin, kEtaMax]).
  Slice slice(float roughness, float eta) const;

  /// The quadrature used for the nodes, for any parameters (tests and table building);
  /// `n` points per axis.
  static double fbar_quadrature(float mu, float roughness, float eta, int n);
  /// cos(theta) of mu node k.
  static float mu_node(int k);

 private:
  CoatTable();
  int row_index(int r, int e) const { return r * kEtaCount + e; }
  std::vector<float> delta_;      // Fbar - F, [roughness][eta][mu]
  std::vector<float> delta_avg_;  // int delta 2 mu dmu, [roughness][eta]
};

}  // namespace dermis
