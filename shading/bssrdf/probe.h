#pragma once
/// Probe sampling and hit weights of the BSSRDF, knowing nothing of rays or scenes: the
/// caller traces the returned segment against the surfaces of the shading point's SSS set,
/// collects all hits, and asks here for each hit's weight (the SampleSp / PDF_Sp split of
/// pbrt-v4's bssrdf.h, with the full method of the paper below).
///
/// Reference: A. King, C. Kulla, A. Conty, M. Fajardo, "BSSRDF Importance Sampling",
/// SIGGRAPH 2013 talk: disk probes along the three axes of the shading frame (u 1/4, v 1/4,
/// n 1/2) combined by MIS, the axis random number reused for the radius, MIS over the
/// lobes of weighted sums of profiles, all hits along the probe (or one chosen among them).
///
/// Geometry of one probe: a strategy is a triple (axis a, channel c, lobe k). A disk point
/// is drawn at radius r ~ lobe k's pdf_disk and angle phi, in the plane through xo
/// perpendicular to axis a; the probe is the chord of the sphere of radius Rmax around xo
/// through that point, parallel to a: from p + h a to p - h a with h = sqrt(Rmax^2 - r^2).
/// Rmax is RgbProfile::rmax(), one sphere for every strategy so that they all cover the
/// same region and their MIS combination is consistent; each lobe's radius distribution is
/// still truncated at the lobe's own rmax().
///
/// Density of a hit: a probe along a finds the surface point xi (normal ni) with area
/// density P_s q_s(xi), P_s = p_axis(a) p_channel(c) p_lobe(k | c) and
/// q_s(xi) = pdf_disk_k(r_a(xi)) |a . ni|, r_a being the distance from xo to xi projected on
/// the plane perpendicular to a (the |a . ni| converts disk area into surface area). With
/// every hit of the probe kept, the expected number of hits per unit surface area at xi is
/// probe_pdf(xi) = sum_s P_s q_s(xi), so E[sum_hits g(xi) / probe_pdf(xi)] is the integral
/// of g over the surface inside the Rmax sphere, however many times a probe crosses it.

#include <array>
#include <optional>
#include <span>

#include "shading/bssrdf/profile.h"
#include "src/core/frame.h"

namespace dermis {

/// Which axes probes run along. `normal` is the baseline of King et al. 2013 (p_n = 1): unbiased only
/// where no surface inside the sphere is parallel to n (such surfaces are never hit).
/// `split` goes beyond King et al.: every sample traces one probe along EACH axis (the one
/// random number reused for channel, lobe and radius of each), and the hits of all three are
/// combined by the multi-sample balance (or power) heuristic, each axis counting with
/// probability 1. On flat ground the u and v probes find nothing and the n probe carries
/// an exactly importance-sampled weight, so the factor-2 variance of `mis` there is gone, at
/// three probe rays per sample.
enum class ProbeAxes { mis, normal, split };
/// How the lobe is chosen within a channel: by lobe weight with MIS over the lobes
/// (`mis`), or always the channel's widest lobe (`widest`, King et al.'s baseline; the pdf is
/// then that lobe's alone).
enum class LobeSampling { mis, widest };
/// Multiple importance sampling weights of a hit: the balance heuristic (the probe pdf
/// above) or the power heuristic with beta = 2 (see probe_hit_weight).
enum class MisHeuristic { balance, power };
/// Whether the integrator shades all hits of a probe or one chosen by choose_hit(). Not
/// used by the functions here (each hit's weight is the same either way); carried for the
/// material and the integrator.
enum class ProbeHits { all, one };
/// How the colour channels share the probes. `mis` (King et al.): one probe per sample, its
/// channel chosen among the active ones (uniformly in the seed; ChannelWeights), every hit
/// weighted for all channels by MIS over the channels' profiles, in the one sphere of RgbProfile::rmax(). `each` goes
/// beyond the seed: one probe per active channel per sample, each channel estimated from its
/// own probe's hits only (MIS over the axes and that channel's lobes), in that channel's own
/// sphere (ChannelProfile::rmax()). Where the surface is flat within the radius a channel's
/// hit weight is then exactly its albedo (times the axis factor), whereas `mis` weighs a hit
/// by R_c(r) / mean_c' R_c'(r), 0 to 3 times the ideal when the radii differ; the price is
/// a probe and an exit light sample per channel.
enum class ProbeChannels { mis, each };
/// With `mis` channels, how often each active channel is chosen for the probe:
/// `uniform` (King et al.), or `spread`: in proportion to rmax_c^0.4 (spread_channel_weights),
/// more probes for the wider profiles. Why: a wide channel's estimate varies over more of the
/// surface and its light (the probe's 1/cos factors on curved ground, the exit's lighting
/// across the disk), and in stratified sampling the error falls fastest with probes in
/// proportion to each channel's standard deviation (Neyman's allocation). On bench/cycles'
/// head (skin radii 1 : 0.2 : 0.1) the per-channel variances of the 256-sample mean at fixed
/// points, 0.0100 / 0.0017 / 0.0022 with uniform choice, put that allocation at 0.53 / 0.22 /
/// 0.25; rmax^0.4 gives 0.52 / 0.27 / 0.21 and the variance of the 256-sample mean fell by
/// 30-35 % (three seeds; bench/cycles/RESULTS.md step 9). Equal radii give equal weights.
enum class ChannelWeights { uniform, spread };

struct ProbeOptions {
  ProbeAxes axes = ProbeAxes::mis;
  LobeSampling lobes = LobeSampling::mis;
  MisHeuristic heuristic = MisHeuristic::balance;
  ProbeHits hits = ProbeHits::all;
  ProbeChannels channels = ProbeChannels::mis;
  /// `mis` channels only (`each` takes every channel); applied where the material builds its
  /// profiles (Material::profile_at), which then carry the weights (RgbProfile::channel_weight).
  ChannelWeights channel_weights = ChannelWeights::uniform;
  /// `mis` only: probability of the normal axis; the two tangents share the rest equally.
  /// King et al.'s 1/2 (u 1/4, v 1/4, n 1/2) here; in (0, 1). Materials default to
  /// kMaterialNormalProbability instead (SubsurfaceDesc).
  float normal_probability = kSeedNormalProbability;
  static constexpr float kSeedNormalProbability = 0.5f;
  /// The subsurface material's default p_n, 3/4: measured better than the seed's 1/2 on
  /// bench/cycles' head, static and moving (bench/cycles/RESULTS.md). Flat ground is most of
  /// a smooth object, and there a normal probe carries 1 / p_n times the ideal weight while a
  /// tangent probe finds almost nothing, so the per-sample variance falls by about 2x; steep
  /// regions pay: their tangent probes, 1/8 each instead of 1/4, carry twice the weight. It also keeps
  /// the normal probes' three channel intervals of u1 dyadic ([1/4, 1/2), [1/2, 3/4),
  /// [3/4, 1)), so each channel's probes stay an exact (0,2)-net of the pixel's samples.
  static constexpr float kMaterialNormalProbability = 0.75f;
  /// The subsurface material's default heuristic, power: on bench/cycles' head (an object
  /// much larger than the profile) the balance heuristic hands the tangent probes' hits a
  /// share of the estimate where the normal probes cover the surface well, and those hits
  /// (a grazing chord meets the surface or not) stratify poorly; the power heuristic leaves
  /// them less (CPU time to equal RMSE against Cycles 0.93x -> 0.88x static, 0.80x -> 0.63x
  /// moving; 1.5x less variance at 64 spp). Where the profile is as wide as the object
  /// (examples/04_subsurface) balance is 5-15 % better; that shot sets it.
  static constexpr MisHeuristic kMaterialHeuristic = MisHeuristic::power;
  /// `mis` only: p_n chosen per shading point from how fast the surface turns there at the
  /// profile's scale (normal_probability_at) instead of normal_probability.
  bool adaptive_normal_probability = false;
};

/// The p_n of `o` at a shading point where the surface turns at `curvature` (1/length): with
/// adaptive_normal_probability the tangent axes take p_t = clamp(curvature * r75, 1/12, 1/2)
/// together, r75 the radius that holds 3/4 of the widest channel's widest lobe (the normal
/// turns by about curvature * r75 radians across most of the profile: where that is small the
/// surface is flat at the profile's scale and a tangent probe finds little), so p_n is in
/// [1/2, 11/12]; otherwise o.normal_probability. Why the floor 1/12: where two flat
/// surfaces meet at a corner the curvature says flat, and the tangent probes that find the
/// other surface carry 1 / p_t; with 1/16 the concave-corner test shape's estimate was off by
/// 5.7 standard errors at 64 spp (its tail not yet sampled), with 1/12 it is not. Any p_n in (0, 1) is unbiased as long as the
/// probes of a shading point and their weights use the same one.
/// A negative curvature (unknown: a mesh without normals) gives o.normal_probability too.
/// `r75` is profile_r75 of the profile at the point.
float normal_probability_at(const ProbeOptions& o, float r75, float curvature);
/// The radius that holds 3/4 of the widest active channel's widest lobe (length): the
/// profile's scale for normal_probability_at.
float profile_r75(const RgbProfile& profile);

/// Axis indices of the shading frame: 0 = s (King et al.'s u), 1 = t (v), 2 = n.
inline Vec3 frame_axis(const Frame& f, int axis) { return axis == 0 ? f.s : (axis == 1 ? f.t : f.n); }
/// Probability of choosing `axis`: (1 - p_n, 1 - p_n, 2 p_n) / 2 for mis with
/// p_n = o.normal_probability, (0, 0, 1) for normal, 1 for each axis with split.
inline float axis_probability(int axis, const ProbeOptions& o) {
  if (o.axes == ProbeAxes::normal) return axis == 2 ? 1.0f : 0.0f;
  if (o.axes == ProbeAxes::split) return 1.0f;
  return axis == 2 ? o.normal_probability : 0.5f * (1 - o.normal_probability);
}
/// The same with the seed's p_n = 1/2: (1/4, 1/4, 1/2) for mis.
inline float axis_probability(int axis, ProbeAxes axes) {
  ProbeOptions o;
  o.axes = axes;
  return axis_probability(axis, o);
}
/// Probability of choosing channel c: its RgbProfile::channel_weight over those of the
/// active channels (albedo > 0; uniform where a weight is not positive), 0 for the others.
/// Why not by albedo: a dark channel still needs its own radius sampled, and its variance
/// is not smaller for having a low albedo.
float channel_probability(const RgbProfile& profile, int c);
/// channel_probability of the three channels, computed once.
std::array<float, 3> channel_probabilities(const RgbProfile& profile);
/// The `spread` channel weights of `profile`: rmax_c^0.4 of each active channel relative to
/// the widest (ChannelWeights), 0 for the inactive ones.
Rgb spread_channel_weights(const RgbProfile& profile);
/// The radius of the sphere that bounds the probes of `channel`: RgbProfile::rmax() with
/// `mis` channels (one sphere for all), the channel's own ChannelProfile::rmax() with `each`.
float probe_sphere_radius(const RgbProfile& profile, int channel, const ProbeOptions& options);
/// Probability of lobe k given channel c: its weight (mis), or 1 for the widest lobe and
/// 0 for the others (widest).
float lobe_probability(const RgbProfile& profile, int c, int k, LobeSampling lobes);

/// A sampled probe in world space, with the strategy that generated it.
struct ProbeSegment {
  Vec3 start, end;   ///< chord of the Rmax sphere, from start to end along -axis
  int axis = 2;      ///< 0 = frame.s, 1 = frame.t, 2 = frame.n
  int channel = 0;   ///< colour channel whose profile drew the radius
  int lobe = 0;      ///< index into profile.channels[channel].lobes
  float radius = 0;  ///< distance of the chord from xo (length)
};

/// Samples a probe around xo (world space) with the shading frame `frame` (orthonormal).
/// u1 in [0,1) picks the axis (s below (1 - p_n)/2, t below 1 - p_n, n above) and is
/// reused, rescaled into [0,1) at each step, for the channel, then the lobe, then the radius.
/// So u1 is cut into consecutive leaves, one per (axis, channel, lobe); the odd leaves (in
/// that order) take the radius's number mirrored (1 - u), so that the radius is continuous
/// in u1 across the cuts (better stratified by low-discrepancy u1; the density is the same).
/// u2 in [0,1) gives phi = 2 pi u2 about the axis,
/// measured from the next axis in cyclic order (s -> t, n; t -> n, s; n -> s, t).
/// nullopt when no channel is active or the chord is degenerate (r = Rmax).
/// With `each` channels the caller names the channel (`channel` >= 0, an active one) and u1
/// skips the channel step; with `mis` channels `channel` must be -1.
std::optional<ProbeSegment> sample_probe(Vec3 xo, const Frame& frame, const RgbProfile& profile, float u1, float u2,
                                         const ProbeOptions& options = {}, int channel = -1);
/// The same along a given axis (for `split`): u1 goes to the channel, lobe and radius (its
/// leaves counted from 0).
std::optional<ProbeSegment> sample_probe_along(Vec3 xo, const Frame& frame, const RgbProfile& profile, int axis,
                                               float u1, float u2, const ProbeOptions& options = {},
                                               int channel = -1);

/// Disk density of the probes along `axis` at the hit xi: sum_c sum_k p_c p_k pdf_k(r_axis)
/// per unit area of that axis's disk (1/length^2), excluding p_axis and |axis . ni|;
/// 0 outside the Rmax sphere. With `each` channels: channel `channel`'s probes alone
/// (sum_k p_k pdf_k, p_c counted as 1) in that channel's sphere.
float probe_disk_density(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, int axis,
                         const ProbeOptions& options = {}, int channel = -1);

/// Area density (per unit surface area at xi, 1/length^2) of finding the surface point xi
/// with normal ni (unit; either orientation) with one probe:
/// sum_axis p_axis probe_disk_density(axis) |axis . ni|. 0 outside the Rmax sphere.
/// With `each` channels: that of channel `channel`'s own probe.
float probe_pdf(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, Vec3 ni,
                const ProbeOptions& options = {}, int channel = -1);

/// The factor (length^2) that turns a hit's integrand g(xi) into an unbiased estimate
/// of the integral of g over the surface inside the sphere when summed over all hits of
/// the probe `generated_by`:
/// - balance: 1 / probe_pdf(xi);
/// - power: w_s / (P_s q_s) = P_s q_s / sum_t (P_t q_t)^2, where s is the strategy
///   (axis, channel, lobe) that generated the probe. All hits of one probe share its
///   strategy, so with all hits kept E = sum_s integral of w_s g = integral of g since the
///   weights sum to one at every point (Veach's one-sample model, applied per hit).
/// 0 where the density is 0 (a hit the probe could not have produced, e.g. rounded just
/// outside the sphere); never inf or NaN. With `each` channels the strategies are those of
/// the probe's own channel (generated_by.channel), and the weight applies to that channel
/// alone.
float probe_hit_weight(Vec3 xo, const Frame& frame, const RgbProfile& profile, const ProbeSegment& generated_by,
                       Vec3 xi, Vec3 ni, const ProbeOptions& options = {});

/// With `each` channels: the factor that turns a hit's integrand into an estimate of its
/// integral for EVERY channel when the hits of all the channels' probes of one sample are
/// summed: the multi-sample balance heuristic over the channels, 1 / sum_c probe_pdf(c) over
/// the active channels (each traced once per sample). For what one hit chosen among all of
/// them carries for every channel (the path's continuation), where a channel-only weight
/// would leave the other two channels to the other probes' hits. 0 where no probe reaches.
float probe_all_channels_weight(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, Vec3 ni,
                                const ProbeOptions& options);

/// Streaming weighted reservoir of one candidate driven by ONE random number: candidate i
/// replaces the selection with probability w_i / (w_1 + ... + w_i), the number being
/// rescaled into [0,1) after each decision, so the final selection is j with probability
/// w_j / sum w, deterministic given u (King et al. 2013: "choose one hit among all probe hits").
class WeightedReservoir {
 public:
  explicit WeightedReservoir(float u) : u_(u) {}
  /// Offers candidate `index` with weight >= 0 (non-finite and non-positive weights are
  /// never chosen). Returns true if it became the selection.
  bool add(int index, float weight);
  /// The selected index, or -1 while every weight was zero.
  int selected() const { return selected_; }
  /// Sum of the weights offered.
  double total() const { return total_; }
  /// Probability that the current selection was the one chosen: its weight / total.
  float probability() const { return selected_ < 0 ? 0.0f : float(selected_weight_ / total_); }

 private:
  double u_;
  double total_ = 0;
  double selected_weight_ = 0;
  int selected_ = -1;
};

struct HitChoice {
  int index = -1;         ///< chosen hit
  float probability = 0;  ///< its probability weight / sum of weights; divide it out
};
/// One hit among `weights` (one per hit) chosen with probability proportional to its weight
/// by WeightedReservoir; nullopt if all weights are zero. With `one`, the integrator
/// shades only that hit with its contribution divided by `probability`.
std::optional<HitChoice> choose_hit(std::span<const float> weights, float u);

}  // namespace dermis
