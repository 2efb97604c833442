// Radial profiles: closed forms, CDFs and their inverses.
// King et al. 2013 (cubic, Gaussian, Rmax); Christensen and Burley 2015 (normalized
// diffusion, eq. 2-3 and the fits of eq. 5, 6, 8); d'Eon and Luebke 2007 (skin Gaussians).
#include "shading/bssrdf/profile.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "src/core/check.h"
#include "src/core/vec.h"

namespace dermis {
namespace {

constexpr double kPiD = std::numbers::pi;

// why: Burley's profile has an integrable 1/r singularity. Clamping r at 1e-7 d keeps
// R and its disk density finite at r = 0 (a sample of u = 0 lands there), so a hit at the
// centre gives a finite R/pdf instead of inf/inf; the clamp moves only 1e-7/4 of the
// lobe's mass, far below float resolution of anything built on it.
constexpr double kBurleyMinRadius = 1e-7;

// Cubic CDF in t = r / Rmax: integral of 20 t (1 - t)^3, i.e. 10t^2 - 20t^3 + 15t^4 - 4t^5
// (Horner form: no cancellation near t = 0, where most of the precision matters).
double cubic_cdf_t(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (10 + t * (-20 + t * (15 - 4 * t)));
}
double cubic_pdf_t(double t) { return 20 * t * (1 - t) * (1 - t) * (1 - t); }

// Newton's method on a monotone CDF, safeguarded by bisection on a bracket that always
// contains the root: cdf(lo) <= target <= cdf(hi) holds initially and after every step.
template <class Cdf, class Pdf>
double invert_monotone(const Cdf& cdf, const Pdf& pdf, double target, double lo, double hi, double guess) {
  double x = std::clamp(guess, lo, hi);
  for (int i = 0; i < 64; ++i) {
    double f = cdf(x) - target;
    if (f < 0)
      lo = x;
    else
      hi = x;
    double slope = pdf(x);
    double next = slope > 0 ? x - f / slope : 0.5 * (lo + hi);
    // why: where the pdf vanishes (both ends of the cubic) a Newton step overshoots;
    // fall back to bisection whenever it would leave the bracket.
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-15 * std::max(1.0, std::abs(x))) return next;
    x = next;
  }
  return x;
}

// Inverse of Burley's untruncated CDF in x = r/d: with y = e^(-x/3) the CDF is
// 1 - y^3/4 - 3y/4, so y solves the depressed cubic y^3 + 3y = 4(1 - m), whose one real
// root is y = 2 sinh(asinh(2(1 - m)) / 3) (Cardano through hyperbolic functions: no
// cancellation as m -> 1, unlike the difference of two cube roots).
double burley_inverse_cdf_x(double m) {
  if (m <= 0) return 0;
  double y = 2 * std::sinh(std::asinh(2 * (1 - m)) / 3);
  return std::max(0.0, -3 * std::log(y));  // why max: y rounds to 1 + ulp for tiny m
}

double burley_cdf_x(double x) {
  // why expm1: 1 - e^-x/4 - 3 e^(-x/3)/4 cancels for small x.
  return -0.25 * std::expm1(-x) - 0.75 * std::expm1(-x / 3);
}

}  // namespace

Lobe Lobe::cubic(float rmax) {
  DERMIS_CHECK(rmax > 0 && std::isfinite(rmax));
  return Lobe(LobeKind::cubic, rmax, rmax, 1.0);
}

Lobe Lobe::gaussian(float variance, float cdf_fraction) {
  DERMIS_CHECK(variance > 0 && std::isfinite(variance));
  DERMIS_CHECK(cdf_fraction > 0 && cdf_fraction < 1);
  double v = variance;
  float rmax = float(std::sqrt(-2 * v * std::log1p(-double(cdf_fraction))));
  // why recomputed from the float rmax: the renormalization must be exact for the radius
  // actually stored, or pdf_disk would integrate to 1 +- float rounding of rmax.
  double kept = -std::expm1(-double(rmax) * double(rmax) / (2 * v));
  return Lobe(LobeKind::gaussian, variance, rmax, kept);
}

Lobe Lobe::burley(float d, float cdf_fraction) {
  DERMIS_CHECK(d > 0 && std::isfinite(d));
  DERMIS_CHECK(cdf_fraction > 0 && cdf_fraction < 1);
  // why remembered: a textured albedo builds a profile per shading point, always with the
  // same fraction; its inverse CDF (asinh, sinh, log) was a visible part of that cost.
  // The mass kept is the CDF at the unrounded x: rounding rmax to float moves the edge by
  // 6e-8 of itself, where the density is 1e-3 of its peak, so the two masses differ by
  // about 1e-10 (the CDF's two exponentials per lobe are saved).
  struct Memo {
    float fraction = -1;
    double x = 0, kept = 0;
  };
  thread_local Memo memo;
  if (memo.fraction != cdf_fraction) {
    const double x = burley_inverse_cdf_x(cdf_fraction);
    memo = {cdf_fraction, x, burley_cdf_x(x)};
  }
  float rmax = float(double(d) * memo.x);
  return Lobe(LobeKind::burley, d, rmax, memo.kept);
}

float Lobe::eval_untruncated(float r) const {
  double rr = std::max(0.0, double(r));
  double p = param_;
  switch (kind_) {
    case LobeKind::cubic: {
      if (rr >= p) return 0;
      double s = p - rr;
      return float(10 * s * s * s / (kPiD * p * p * p * p * p));
    }
    case LobeKind::gaussian:
      return float(std::exp(-rr * rr / (2 * p)) / (2 * kPiD * p));
    case LobeKind::burley: {
      rr = std::max(rr, kBurleyMinRadius * p);
      return float((std::exp(-rr / p) + std::exp(-rr / (3 * p))) / (8 * kPiD * p * rr));
    }
  }
  return 0;
}

double Lobe::cdf_untruncated(double r) const {
  double rr = std::max(0.0, r);
  double p = param_;
  switch (kind_) {
    case LobeKind::cubic:
      return cubic_cdf_t(rr / p);
    case LobeKind::gaussian:
      return -std::expm1(-rr * rr / (2 * p));
    case LobeKind::burley:
      return burley_cdf_x(rr / p);
  }
  return 0;
}

float Lobe::pdf_disk(float r) const {
  if (!(r < rmax_)) return 0;
  return float(double(eval_untruncated(r)) / kept_);
}

double Lobe::cdf(double r) const {
  if (r >= double(rmax_)) return 1;
  return std::min(1.0, cdf_untruncated(r) / kept_);
}

float Lobe::sample_radius(float u) const {
  double uu = std::clamp(double(u), 0.0, 1.0);
  double m = uu * kept_;  // target mass of the untruncated profile
  double r = 0;
  switch (kind_) {
    case LobeKind::cubic: {
      // why this guess: F ~ 10 t^2 near 0 and 1 - F ~ 5 (1-t)^4 near 1.
      double guess = m < 0.5 ? std::sqrt(m / 10) : 1 - std::pow((1 - m) / 5, 0.25);
      double t = invert_monotone(cubic_cdf_t, cubic_pdf_t, m, 0.0, 1.0, guess);
      r = t * param_;
      break;
    }
    case LobeKind::gaussian:
      r = std::sqrt(-2 * double(param_) * std::log1p(-m));
      break;
    case LobeKind::burley:
      r = double(param_) * burley_inverse_cdf_x(m);
      break;
  }
  return std::clamp(float(r), 0.0f, rmax_);
}

float Lobe::quantile(float u) const {
  if (kind_ != LobeKind::burley) return sample_radius(u);
  // why remembered: a textured albedo rebuilds the profile per shading point and asks for
  // the same fraction of every Burley lobe (profile_r75: 3/4 of the kept mass, the same for
  // every d); the inverse (asinh, sinh, log) is then computed once per thread. With one
  // memo shared with sample_radius, the probes' radii evicted it at every point (3 % of a
  // textured render, in libm).
  struct Memo {
    double m = -1, x = 0;
  };
  thread_local Memo memo;
  const double m = std::clamp(double(u), 0.0, 1.0) * kept_;
  if (memo.m != m) memo = {m, burley_inverse_cdf_x(m)};
  return std::clamp(float(double(param_) * memo.x), 0.0f, rmax_);
}

Lobe Lobe::truncated(float r) const {
  if (!(r > 0) || !std::isfinite(r) || r >= rmax_) return *this;
  // why the kept mass from the float radius: pdf_disk must integrate to 1 over the disk
  // actually stored (as the factories do).
  double kept = cdf_untruncated(double(r));
  // why a floor: pdf_disk divides by the kept mass in float; below 1e-6 of it (an object a
  // millionth of its profile's scale) keep the lobe whole rather than risk an overflow.
  if (!(kept > 1e-6)) return *this;
  return Lobe(kind_, param_, r, kept);
}

ChannelProfile ChannelProfile::normalized(const LobeList& lobes) {
  ChannelProfile c;
  for (const WeightedLobe& l : lobes)
    if (keeps_weight(l.weight)) c.lobes.push_back(l);
  c.normalize_weights();
  return c;
}

void ChannelProfile::normalize_weights() {
  double sum = 0;
  for (const WeightedLobe& l : lobes) sum += l.weight;
  DERMIS_CHECK(sum > 0);
  for (WeightedLobe& l : lobes) l.weight = float(double(l.weight) / sum);
}

float ChannelProfile::eval(float r) const {
  float sum = 0;
  for (const WeightedLobe& l : lobes) sum += l.weight * l.lobe.eval(r);
  return sum;
}

float ChannelProfile::rmax() const {
  float m = 0;
  for (const WeightedLobe& l : lobes) m = std::max(m, l.lobe.rmax());
  return m;
}

int ChannelProfile::widest() const {
  int best = -1;
  for (int k = 0; k < int(lobes.size()); ++k)
    if (best < 0 || lobes[k].lobe.rmax() > lobes[best].lobe.rmax() ||
        (lobes[k].lobe.rmax() == lobes[best].lobe.rmax() &&
         lobes[k].lobe.kept_fraction() < lobes[best].lobe.kept_fraction()))
      best = k;
  return best;
}

Rgb RgbProfile::eval(float r) const {
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = albedo[c] > 0 ? albedo[c] * channels[c].eval(r) : 0.0f;
  return out;
}

Rgb RgbProfile::shape(float r) const {
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = active(c) ? channels[c].eval(r) : 0.0f;
  return out;
}

int RgbProfile::active_count() const {
  int n = 0;
  for (int c = 0; c < 3; ++c) n += active(c) ? 1 : 0;
  return n;
}

float RgbProfile::rmax() const {
  float m = 0;
  for (int c = 0; c < 3; ++c)
    if (active(c)) m = std::max(m, channels[c].rmax());
  return m;
}

RgbProfile RgbProfile::truncated(float r) const {
  RgbProfile t = *this;
  for (ChannelProfile& ch : t.channels)
    for (WeightedLobe& l : ch.lobes) l.lobe = l.lobe.truncated(r);
  return t;
}

float burley_scaling(float albedo, BurleyFit fit) {
  float a = clamp01(albedo);
  switch (fit) {
    case BurleyFit::searchlight_mfp: {
      float x = std::abs(a - 0.8f);
      return 1.85f - a + 7 * x * x * x;
    }
    case BurleyFit::diffuse_mfp:
      return 1.9f - a + 3.5f * sqr(a - 0.8f);
    case BurleyFit::searchlight_dmfp:
      return 3.5f + 100 * sqr(sqr(a - 0.33f));
  }
  return 1;
}

namespace {

// why not inlined: inlined, its lobe was assembled on the stack from narrow stores and copied
// into the list as wide loads, which stall store forwarding (a tenth of a textured point's
// profile build); called, it writes the list's element directly.
[[gnu::noinline]] Lobe make_lobe(LobeKind kind, float radius, float albedo, BurleyFit fit) {
  DERMIS_CHECK(radius > 0 && std::isfinite(radius));
  switch (kind) {
    case LobeKind::cubic:
      return Lobe::cubic(radius);
    case LobeKind::gaussian:
      // why double: the float square of a radius below 1e-19 underflows to a zero variance.
      return Lobe::gaussian(float(double(radius) * radius));
    case LobeKind::burley:
      return Lobe::burley(radius / burley_scaling(albedo, fit));
  }
  return Lobe::cubic(radius);
}

}  // namespace

RgbProfile ProfileSpec::build(Rgb albedo, float scale) const {
  RgbProfile p;
  p.albedo = albedo;
  for (int c = 0; c < 3; ++c) {
    // why: a channel with no lobe (or no albedo) stays empty and inactive; its eval is 0.
    if (!(albedo[c] > 0)) {
      p.albedo[c] = 0;
      continue;
    }
    // In place, the weights ChannelProfile::normalized keeps (built per textured shading
    // point: no list to copy).
    ChannelProfile& ch = p.channels[c];
    for (const LobeSpec& s : lobes)
      if (ChannelProfile::keeps_weight(s.weight[c]))
        ch.lobes.push_back_made([&] {
          return WeightedLobe{make_lobe(s.kind, s.radius[c] * scale, albedo[c], fit), s.weight[c]};
        });
    if (ch.lobes.empty()) {
      p.albedo[c] = 0;
      continue;
    }
    ch.normalize_weights();
  }
  return p;
}

RgbProfile make_mixture_profile(Rgb albedo, const std::vector<LobeSpec>& lobes, float scale, BurleyFit fit) {
  ProfileSpec spec;
  spec.fit = fit;
  for (const LobeSpec& l : lobes) spec.lobes.push_back(l);
  return spec.build(albedo, scale);
}

RgbProfile make_burley_profile(Rgb albedo, Rgb radius, float scale, BurleyFit fit) {
  return make_mixture_profile(albedo, {LobeSpec{LobeKind::burley, Rgb(1), radius}}, scale, fit);
}

RgbProfile make_cubic_profile(Rgb albedo, Rgb radius, float scale) {
  return make_mixture_profile(albedo, {LobeSpec{LobeKind::cubic, Rgb(1), radius}}, scale);
}

RgbProfile make_gaussian_profile(Rgb albedo, Rgb radius, float scale) {
  return make_mixture_profile(albedo, {LobeSpec{LobeKind::gaussian, Rgb(1), radius}}, scale);
}

RgbProfile make_skin_profile(Rgb albedo, float scene_units_per_mm) {
  // d'Eon and Luebke 2007, GPU Gems 3 ch. 14: variances in mm^2 and RGB weights (each
  // channel's weights sum to one).
  struct G {
    float variance_mm2;
    Rgb weight;
  };
  static constexpr G kSkin[] = {{0.0064f, {0.233f, 0.455f, 0.649f}}, {0.0484f, {0.100f, 0.336f, 0.344f}},
                                {0.187f, {0.118f, 0.198f, 0.0f}},    {0.567f, {0.113f, 0.007f, 0.007f}},
                                {1.99f, {0.358f, 0.004f, 0.0f}},     {7.41f, {0.078f, 0.0f, 0.0f}}};
  std::vector<LobeSpec> lobes;
  for (const G& g : kSkin) lobes.push_back({LobeKind::gaussian, g.weight, Rgb(std::sqrt(g.variance_mm2))});
  return make_mixture_profile(albedo, lobes, scene_units_per_mm);
}

}  // namespace dermis
