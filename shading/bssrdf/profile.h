#pragma once
/// Radial reflectance profiles R(r) of the BSSRDF, their disk densities and radius sampling.
///
/// References:
/// - A. King, C. Kulla, A. Conty, M. Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013
///   talk: the cubic and Gaussian profiles, a finite Rmax for every profile, disk sampling
///   of the radius by R(r), weighted sums of profiles.
/// - P. H. Christensen, B. Burley, "Approximate Reflectance Profiles for Efficient
///   Subsurface Scattering", Pixar technical memo 15-04, 2015: the normalized diffusion
///   profile (eq. 2-3) and its albedo-to-shape fits (eq. 5, 6, 8).
/// - E. d'Eon, D. Luebke, "Advanced Techniques for Realistic Real-Time Skin Rendering",
///   GPU Gems 3, ch. 14, 2007: the six-Gaussian skin profile (table of variances/weights).
///
/// Conventions: r is a distance in scene length units; every profile is an area density
/// (units 1/length^2) of a radially symmetric kernel, "normalized" meaning
/// integral_0^inf R(r) 2 pi r dr = 1. Profiles with infinite support (Gaussian, Burley)
/// are truncated at the radius Rmax where their plane integral reaches a stated fraction
/// and renormalized, so that what the renderer integrates and what it samples are the
/// same function and a flat plane returns exactly the albedo.

#include <array>
#include <cmath>
#include <vector>

#include "src/core/fixed_vector.h"
#include "src/core/rgb.h"

namespace dermis {

enum class LobeKind { cubic, gaussian, burley };

/// Fraction of a Gaussian's plane integral kept inside its Rmax: Rmax = sqrt(-2 v ln(1 - f)),
/// about 3.72 standard deviations for 0.999.
inline constexpr float kGaussianCdfFraction = 0.999f;
/// Fraction of a Burley profile's plane integral kept inside its Rmax: for 0.999,
/// Rmax is about 19.86 d (found by inverting the closed-form CDF).
inline constexpr float kBurleyCdfFraction = 0.999f;

/// One radial lobe: a normalized profile with its truncation radius, disk density and
/// inverse-CDF radius sampling. Immutable value type, cheap to copy.
class Lobe {
 public:
  /// A cubic lobe of Rmax 1 (a placeholder for fixed-capacity storage).
  Lobe() = default;
  /// Cubic R(r) = 10 (Rmax - r)^3 / (pi Rmax^5) on [0, Rmax] (compact support, nothing
  /// truncated). `rmax` > 0, length units.
  static Lobe cubic(float rmax);
  /// Gaussian R(r) = exp(-r^2 / 2v) / (2 pi v), `variance` v > 0 in length^2, truncated
  /// where its plane CDF 1 - exp(-r^2 / 2v) reaches `cdf_fraction` in (0, 1).
  static Lobe gaussian(float variance, float cdf_fraction = kGaussianCdfFraction);
  /// Christensen-Burley normalized diffusion R(r) = (e^(-r/d) + e^(-r/3d)) / (8 pi d r)
  /// with shape `d` > 0 (length), truncated where its plane CDF
  /// 1 - e^(-r/d)/4 - 3 e^(-r/3d)/4 reaches `cdf_fraction` in (0, 1).
  static Lobe burley(float d, float cdf_fraction = kBurleyCdfFraction);

  LobeKind kind() const { return kind_; }
  /// The lobe's own parameter: Rmax (cubic), variance v (Gaussian) or shape d (Burley).
  float parameter() const { return param_; }
  /// Radius beyond which the lobe is zero (length).
  float rmax() const { return rmax_; }
  /// Fraction of the untruncated profile's plane integral inside rmax() (1 for cubic).
  float kept_fraction() const { return float(kept_); }

  /// The paper's closed form over the whole plane (1/length^2); integrates to 1 over the
  /// plane. Burley's 1/r singularity is clamped at r = 1e-7 d (see profile.cpp).
  float eval_untruncated(float r) const;
  /// Mass of the untruncated profile inside radius r, in [0, 1].
  double cdf_untruncated(double r) const;
  /// The truncated, renormalized profile: eval_untruncated(r) / kept_fraction() for
  /// r < rmax(), 0 beyond (1/length^2). This is the lobe's R(r) everywhere in the BSSRDF
  /// and, at the same time, the area density of the disk points sample_radius() produces
  /// (per unit area of the disk, integral over the disk of radius rmax() = 1).
  float pdf_disk(float r) const;
  float eval(float r) const { return pdf_disk(r); }
  /// Mass of pdf_disk inside radius r, in [0, 1] (1 at and beyond rmax()).
  double cdf(double r) const;
  /// Radius with cdf(radius) = u for u in [0, 1): closed form for the Gaussian and Burley
  /// (a depressed cubic in e^(-r/3d)), Newton safeguarded by bisection on the bracket
  /// [0, rmax] for the cubic, whose CDF 1 - 5(1-t)^4 + 4(1-t)^5 is a quintic in t = r/Rmax.
  /// Returns a radius in [0, rmax()].
  float sample_radius(float u) const;
  /// sample_radius(u), remembered per thread for a Burley lobe's last fixed fraction: for a
  /// quantile asked at every shading point with the same u (profile_r75), where the
  /// probes' own radii (a new u each) come between two such calls.
  float quantile(float u) const;
  /// The same lobe cut at radius min(r, rmax()) and renormalized there: a sampling density
  /// for a shading point whose surfaces all lie within r (the probes' disks, see
  /// RgbProfile::truncated). *this when r >= rmax(), when r is not positive and finite, or
  /// when less than 1e-6 of the lobe's mass is inside r.
  Lobe truncated(float r) const;

 private:
  Lobe(LobeKind kind, float param, float rmax, double kept) : kind_(kind), param_(param), rmax_(rmax), kept_(kept) {}
  LobeKind kind_ = LobeKind::cubic;
  float param_ = 1;
  float rmax_ = 1;
  double kept_ = 1;
};

/// A lobe and its weight in a channel's mixture.
struct WeightedLobe {
  Lobe lobe;
  float weight = 1;
};

/// Most lobes one channel's profile holds (d'Eon and Luebke's skin has six).
inline constexpr size_t kMaxProfileLobes = 8;
/// A channel's lobes, stored inline: profiles are built per shading point when the albedo
/// or the scale is textured, without heap allocation.
using LobeList = FixedVector<WeightedLobe, kMaxProfileLobes>;

/// One colour channel's profile: sum_k weight_k R_k(r) with weights summing to one, so
/// the channel's shape is normalized over the plane (d'Eon-Luebke style sums of lobes).
struct ChannelProfile {
  LobeList lobes;

  /// Drops non-positive weights and divides by the sum. Requires at least one positive
  /// weight (DERMIS_CHECK: the factories below guarantee it).
  static ChannelProfile normalized(const LobeList& lobes);
  /// Divides the weights, all positive and finite, by their sum (at least one lobe).
  void normalize_weights();
  /// Whether a lobe of this weight is kept in a channel (positive and finite).
  static bool keeps_weight(float w) { return w > 0 && std::isfinite(w); }
  /// Normalized mixture shape at radius r (1/length^2).
  float eval(float r) const;
  /// Largest lobe radius (length); 0 for an empty channel.
  float rmax() const;
  /// Index of the lobe with the largest rmax() (on ties, as after truncation, the one with
  /// the least kept fraction, i.e. the widest before it; then the first); -1 if empty.
  int widest() const;
};

/// The three channels' profiles, their albedos and one shared Rmax. The BSSRDF's spatial
/// term per channel c is eval(r)[c] = albedo[c] * channels[c].eval(r): the albedo is the
/// plane integral (the diffuse reflectance), the channel profile only the normalized shape.
/// Boundary terms (Fresnel or Lambert, fresnel_boundary.h) are separate factors.
struct RgbProfile {
  std::array<ChannelProfile, 3> channels;
  Rgb albedo;
  /// Relative probabilities of choosing each active channel for a probe (channel_probability
  /// normalizes them over the active channels); equal unless set (Material sets the spread
  /// ones of ChannelWeights: spread_channel_weights).
  Rgb channel_weight{1, 1, 1};

  /// albedo[c] * channels[c].eval(r) for each channel (1/length^2).
  Rgb eval(float r) const;
  /// The normalized shape channels[c].eval(r) of each active channel, 0 for the others
  /// (1/length^2): eval(r) without the albedo, for a caller that supplies its own albedo
  /// (albedo blur between the two ends of the BSSRDF).
  Rgb shape(float r) const;
  /// True when channel c takes part in sampling: albedo > 0 and at least one lobe.
  bool active(int c) const { return albedo[c] > 0 && !channels[c].lobes.empty(); }
  /// Number of active channels.
  int active_count() const;
  /// Largest lobe radius over the active channels: the radius of the one sphere around the
  /// shading point that bounds every probe (length); 0 if nothing is active.
  float rmax() const;
  /// Every lobe truncated at r (Lobe::truncated), the albedo and channel weights kept: the
  /// probes' sampling profile at a shading point whose subsurface set lies within r of it.
  /// Sampling within r only loses no hit there, and a probe that could find none is not
  /// drawn. The BSSRDF itself stays this profile.
  RgbProfile truncated(float r) const;
};

/// The albedo-to-shape fits of Christensen and Burley 2015: s(A) such that the profile
/// of albedo A is A s / (8 pi l r) (e^(-s r / l) + e^(-s r / 3l)), i.e. d = l / s, where l is
/// the user's radius. They change only the shape; the plane integral is A for every s.
enum class BurleyFit {
  /// eq. 5, searchlight (perpendicular) illumination, l = mean free path:
  /// s = 1.85 - A + 7 |A - 0.8|^3 (the paper reports ~5.5 % mean relative error vs MC).
  searchlight_mfp,
  /// eq. 6, diffuse surface transmission, l = mean free path:
  /// s = 1.9 - A + 3.5 (A - 0.8)^2 (~3.9 %).
  diffuse_mfp,
  /// eq. 8, searchlight, l = diffuse mean free path (the profile's 1/sigma_tr):
  /// s = 3.5 + 100 (A - 0.33)^4 (~7.7 %).
  searchlight_dmfp,
};
/// The scaling factor s(A) of `fit` for albedo A (clamped to [0, 1]); dimensionless, > 0.
float burley_scaling(float albedo, BurleyFit fit);

/// Burley profile per channel: d[c] = radius[c] * scale / s(albedo[c]). Dermis's default
/// profile uses BurleyFit::searchlight_mfp, `radius` being the mean free path per channel
/// in scene units before `scale`. Requires radius * scale > 0 for active channels.
RgbProfile make_burley_profile(Rgb albedo, Rgb radius, float scale, BurleyFit fit = BurleyFit::searchlight_mfp);
/// Cubic profile per channel with Rmax[c] = radius[c] * scale.
RgbProfile make_cubic_profile(Rgb albedo, Rgb radius, float scale);
/// Gaussian profile per channel with standard deviation radius[c] * scale (v = its square).
RgbProfile make_gaussian_profile(Rgb albedo, Rgb radius, float scale);

/// One lobe of a user-defined mixture: its kind, per-channel weight (normalized per channel
/// over the lobes) and per-channel radius with the meaning of the single-kind factories
/// above (cubic: Rmax; Gaussian: standard deviation; Burley: the fit's length l).
struct LobeSpec {
  LobeKind kind = LobeKind::burley;
  Rgb weight{1};
  Rgb radius{1};
};
/// The recipe of a profile, independent of albedo and scale: its lobes (at most
/// kMaxProfileLobes) and the Burley albedo fit. A material keeps one and builds the
/// RgbProfile at each shading point where its albedo or scale vary (textures).
struct ProfileSpec {
  FixedVector<LobeSpec, kMaxProfileLobes> lobes;
  BurleyFit fit = BurleyFit::searchlight_mfp;

  /// Mixture of `lobes` per channel, every radius multiplied by `scale`; a Burley lobe takes
  /// its shape from the channel's albedo through `fit`. A channel whose weights are all zero,
  /// or whose albedo is 0, is inactive. No heap allocation.
  RgbProfile build(Rgb albedo, float scale) const;
};

/// ProfileSpec{lobes, fit}.build(albedo, scale); at most kMaxProfileLobes lobes.
RgbProfile make_mixture_profile(Rgb albedo, const std::vector<LobeSpec>& lobes, float scale,
                                BurleyFit fit = BurleyFit::searchlight_mfp);
/// d'Eon and Luebke's six-Gaussian skin profile (variances 0.0064 ... 7.41 mm^2 with their
/// per-channel weights), `scene_units_per_mm` converting millimetres to scene units.
RgbProfile make_skin_profile(Rgb albedo, float scene_units_per_mm);

}  // namespace dermis
