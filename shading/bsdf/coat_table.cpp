#include "shading/bsdf/coat_table.h"

#include <algorithm>
#include <cmath>

#include "shading/bsdf/fresnel.h"
#include "shading/bsdf/microfacet.h"
#include "src/core/vec.h"

namespace dermis {
namespace {

// why sqrt(alpha_min) as the first node: below it roughness_to_alpha clamps, so nodes
// there would all hold the same alpha and waste resolution where alpha changes fastest.
const float kRoughnessMin = std::sqrt(GgxDistribution::kMinAlpha);
// why a bias: the directional albedo E of the coat's reflection lobe is at most Fbar
// (G2 <= G1), with no slack at all for a smooth coat, so the table must not fall below the
// true Fbar or the base would take energy the reflection already took. Measured over 8000
// random (roughness, eta, mu), the unbiased table never fell more than 3e-6 below E, but
// the node quadrature alone errs by up to 2e-4 at grazing; 1e-3 covers both with room, at
// the cost of a 0.1 % darker base.
constexpr float kConservativeBias = 1e-3f;
constexpr float kEtaRange = CoatTable::kEtaMax - CoatTable::kEtaMin;

// why quadratic in the eta axis: the grazing band where F rises to one has a width
// ~ sqrt(eta^2 - 1) in mu, narrowest at the low end, so the nodes crowd there.
float eta_node(int e) {
  float s = float(e) / float(CoatTable::kEtaCount - 1);
  return CoatTable::kEtaMin + kEtaRange * s * s;
}

/// cos(wo, m) at the quadrature points of D_wo, with their weights (summing to one).
// why the substitution u1 = 1 - w^2: Heitz's map has square-root singularities at both
// ends of u1 (the disk's centre r = sqrt(u1) and its rim, where the normal's component
// along the view is sqrt(1 - u1)); in w the integrand is smooth and the midpoint rule
// converges as O(1/n^2) instead of O(1/n) (2e-4 instead of 2e-3 at n = 16).
void visible_cosines(float mu, float roughness, int n, std::vector<float>& cosines, std::vector<double>& weights) {
  GgxDistribution ggx(GgxDistribution::roughness_to_alpha(roughness));
  Vec3 wo(safe_sqrt(1 - mu * mu), 0, mu);
  cosines.clear();
  weights.clear();
  for (int i = 0; i < n; ++i) {
    double w = (i + 0.5) / n;
    for (int j = 0; j < n; ++j) {
      Vec3 m = ggx.sample_visible(wo, Vec2(float(1 - w * w), float((j + 0.5) / n)));
      cosines.push_back(dot(wo, m));
      weights.push_back(2 * w / (double(n) * n));
    }
  }
}

double average_fresnel(const std::vector<float>& cosines, const std::vector<double>& weights, float eta) {
  double acc = 0;
  for (size_t k = 0; k < cosines.size(); ++k) acc += weights[k] * fresnel_dielectric(cosines[k], eta);
  return std::clamp(acc, 0.0, 1.0);
}

/// int_0^1 f(mu) 2 mu dmu for f linear between the mu nodes.
double cosine_weighted_integral(const float* f) {
  double acc = 0;
  for (int k = 0; k + 1 < CoatTable::kMuCount; ++k) {
    double a = CoatTable::mu_node(k), b = CoatTable::mu_node(k + 1);
    double fa = f[k], fb = f[k + 1];
    double moment = 2 * (b * b * b - a * a * a) / 3 - a * (b * b - a * a);  // int 2 mu (mu - a)
    acc += fa * (b * b - a * a) + (fb - fa) / (b - a) * moment;
  }
  return acc;
}

}  // namespace

float CoatTable::mu_node(int k) {
  float s = float(k) / float(kMuCount - 1);
  return s * s;
}

double CoatTable::fbar_quadrature(float mu, float roughness, float eta, int n) {
  std::vector<float> cosines;
  std::vector<double> weights;
  visible_cosines(clamp01(mu), roughness, n, cosines, weights);
  return average_fresnel(cosines, weights, eta);
}

CoatTable::CoatTable()
    : delta_(size_t(kRoughnessCount) * kEtaCount * kMuCount), delta_avg_(size_t(kRoughnessCount) * kEtaCount) {
  std::vector<float> cosines;
  std::vector<double> weights;
  for (int r = 0; r < kRoughnessCount; ++r) {
    for (int k = 0; k < kMuCount; ++k) {
      // The visible normals depend on (mu, roughness) only: reuse them for every eta.
      visible_cosines(mu_node(k), roughness_node(r), kQuadrature, cosines, weights);
      for (int e = 0; e < kEtaCount; ++e) {
        double fbar = average_fresnel(cosines, weights, eta_node(e));
        delta_[size_t(row_index(r, e)) * kMuCount + k] =
            float(fbar - fresnel_dielectric(mu_node(k), eta_node(e))) + kConservativeBias;
      }
    }
    for (int e = 0; e < kEtaCount; ++e)
      delta_avg_[row_index(r, e)] = float(cosine_weighted_integral(&delta_[size_t(row_index(r, e)) * kMuCount]));
  }
}

const CoatTable& CoatTable::instance() {
  static const CoatTable table;
  return table;
}

float CoatTable::roughness_node(int r) {
  float s = float(r) / float(CoatTable::kRoughnessCount - 1);
  return kRoughnessMin + (1 - kRoughnessMin) * s * s;
}

CoatTable::RoughnessCell CoatTable::roughness_cell(float roughness) {
  const float rough = std::clamp(std::isfinite(roughness) ? roughness : 0.0f, kRoughnessMin, 1.0f);
  const float r = std::sqrt((rough - kRoughnessMin) / (1 - kRoughnessMin)) * float(kRoughnessCount - 1);
  const int r0 = std::min(int(r), kRoughnessCount - 2);
  return {r0, (rough - roughness_node(r0)) / (roughness_node(r0 + 1) - roughness_node(r0))};
}

CoatTable::Slice CoatTable::slice(float roughness, float eta) const {
  const RoughnessCell cell = roughness_cell(roughness);
  const int r0 = cell.k;
  const float tr = cell.t;
  float eta_c = std::clamp(std::isfinite(eta) ? eta : kEtaMin, kEtaMin, kEtaMax);
  float e = std::sqrt((eta_c - kEtaMin) / kEtaRange) * float(kEtaCount - 1);
  int e0 = std::min(int(e), kEtaCount - 2);
  // why linear in eta (not in the node variable) between nodes: either is a valid
  // interpolant; linear in eta matches the nearly linear growth of Fbar - F with eta.
  float te = (eta_c - eta_node(e0)) / (eta_node(e0 + 1) - eta_node(e0));
  Slice s;
  s.eta = eta_c;
  s.cell = cell;
  const int idx[4] = {row_index(r0, e0), row_index(r0, e0 + 1), row_index(r0 + 1, e0), row_index(r0 + 1, e0 + 1)};
  const float w[4] = {(1 - tr) * (1 - te), (1 - tr) * te, tr * (1 - te), tr * te};
  double delta_avg = 0;
  for (int c = 0; c < 4; ++c) {
    s.rows[c] = &delta_[size_t(idx[c]) * kMuCount];
    s.weights[c] = w[c];
    delta_avg += double(w[c]) * delta_avg_[idx[c]];
  }
  s.transmittance_avg = float(1 - fresnel_dielectric_hemispherical(s.eta) - delta_avg);
  return s;
}

float CoatTable::Slice::fbar(float mu) const {
  mu = clamp01(mu);
  float s = std::sqrt(mu) * float(kMuCount - 1);
  int k = std::min(int(s), kMuCount - 2);
  float a = mu_node(k), b = mu_node(k + 1);
  float t = std::clamp((mu - a) / (b - a), 0.0f, 1.0f);
  float delta = 0;
  for (int c = 0; c < 4; ++c) delta += weights[c] * (rows[c][k] + t * (rows[c][k + 1] - rows[c][k]));
  // why the clamp: the bias can push Fbar above one right at grazing (mu < 2e-3), a
  // region of negligible cosine weight, so transmittance_avg stays exact to ~1e-8.
  return clamp01(fresnel_dielectric(mu, eta) + delta);
}

}  // namespace dermis
