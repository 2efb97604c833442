// Disk probes with axis, channel and lobe MIS, after King, Kulla, Conty and Fajardo,
// "BSSRDF Importance Sampling", SIGGRAPH 2013 talk (see probe.h for the derivation).
#include "shading/bssrdf/probe.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "src/core/check.h"

namespace dermis {
namespace {

// why a slack: hits at the ends of a chord are on the sphere up to float rounding; they
// must keep their density rather than be dropped by a strict test (the band is measure
// zero in exact arithmetic, so either choice is unbiased, but this one loses nothing).
constexpr float kSphereSlack = 1e-5f;

// Rescales u, known to lie in [lo, lo + width), back into [0, 1). Double precision: the
// same number is rescaled up to three times and must keep enough bits for the radius.
double rescale(double u, double lo, double width) {
  return std::clamp((u - lo) / width, 0.0, double(kOneMinusEpsilon));
}

// The two axes spanning the disk of `axis`, in cyclic order.
void disk_axes(const Frame& f, int axis, Vec3& a1, Vec3& a2) {
  a1 = frame_axis(f, (axis + 1) % 3);
  a2 = frame_axis(f, (axis + 2) % 3);
}

// Squared distances of xi from xo projected on the planes perpendicular to s, t and n
// (from local coordinates, which keeps them exact for points on an axis).
struct Projected {
  float d2 = 0;
  float r2[3] = {0, 0, 0};
};
Projected project(Vec3 xo, const Frame& frame, Vec3 xi) {
  Vec3 l = frame.to_local(xi - xo);
  Projected p;
  p.r2[0] = l.y * l.y + l.z * l.z;
  p.r2[1] = l.z * l.z + l.x * l.x;
  p.r2[2] = l.x * l.x + l.y * l.y;
  p.d2 = l.x * l.x + l.y * l.y + l.z * l.z;
  return p;
}

bool inside_sphere(const Projected& p, float rmax) { return p.d2 <= rmax * rmax * (1 + kSphereSlack); }

// The channel probabilities of the strategies: channel_probabilities (`mis`), or 1 for the
// probe's own channel and 0 for the others (`each`, `only` >= 0).
std::array<float, 3> strategy_channel_probabilities(const RgbProfile& profile, const ProbeOptions& o, int only) {
  if (o.channels != ProbeChannels::each) return channel_probabilities(profile);
  std::array<float, 3> p{0, 0, 0};
  if (only >= 0 && only < 3 && profile.active(only)) p[size_t(only)] = 1;
  return p;
}

// Visits every strategy s = (axis, channel, lobe) with a nonzero selection probability
// and its term P_s q_s(xi) of the probe pdf (with `each` channels, channel `only`'s).
template <class F>
void for_each_strategy(const Frame& frame, const RgbProfile& profile, const Projected& p, Vec3 ni,
                       const ProbeOptions& o, int only, const F& visit) {
  const std::array<float, 3> pcs = strategy_channel_probabilities(profile, o, only);
  for (int a = 0; a < 3; ++a) {
    float pa = axis_probability(a, o);
    if (pa == 0) continue;
    float cos_a = std::abs(dot(frame_axis(frame, a), ni));
    float r = std::sqrt(p.r2[a]);
    for (int c = 0; c < 3; ++c) {
      float pc = pcs[size_t(c)];
      if (pc == 0) continue;
      const ChannelProfile& ch = profile.channels[c];
      for (int k = 0; k < int(ch.lobes.size()); ++k) {
        float pk = lobe_probability(profile, c, k, o.lobes);
        if (pk == 0) continue;
        visit(a, c, k, pa * pc * pk * ch.lobes[k].lobe.pdf_disk(r) * cos_a);
      }
    }
  }
}

}  // namespace

std::array<float, 3> channel_probabilities(const RgbProfile& profile) {
  float sum = 0;
  bool valid = true;
  for (int k = 0; k < 3; ++k) {
    if (!profile.active(k)) continue;
    float w = profile.channel_weight[k];
    valid = valid && w > 0 && std::isfinite(w);
    sum += w;
  }
  // why uniform otherwise: every active channel needs probes of its own (another channel's
  // sphere may not reach where its profile does), so none may have a zero weight.
  const bool uniform = !valid || !(sum > 0) || !std::isfinite(sum);
  std::array<float, 3> p{0, 0, 0};
  for (int c = 0; c < 3; ++c)
    if (profile.active(c))
      p[size_t(c)] = uniform ? 1.0f / float(profile.active_count()) : profile.channel_weight[c] / sum;
  return p;
}

float channel_probability(const RgbProfile& profile, int c) {
  return c >= 0 && c < 3 ? channel_probabilities(profile)[size_t(c)] : 0.0f;
}

Rgb spread_channel_weights(const RgbProfile& profile) {
  float widest = profile.rmax();
  Rgb w;
  if (!(widest > 0)) return w;
  // why the widest apart: its weight is 1 exactly, without a power (built per textured point).
  for (int c = 0; c < 3; ++c) {
    if (!profile.active(c)) continue;
    const float ratio = std::max(profile.channels[c].rmax(), 1e-30f) / widest;
    w[c] = ratio == 1.0f ? 1.0f : std::pow(ratio, 0.4f);
  }
  return w;
}

float probe_sphere_radius(const RgbProfile& profile, int channel, const ProbeOptions& o) {
  if (o.channels == ProbeChannels::each)
    return channel >= 0 && channel < 3 && profile.active(channel) ? profile.channels[channel].rmax() : 0.0f;
  return profile.rmax();
}

float profile_r75(const RgbProfile& profile) {
  float r75 = 0;
  for (int c = 0; c < 3; ++c) {
    if (!profile.active(c)) continue;
    const ChannelProfile& ch = profile.channels[c];
    r75 = std::max(r75, ch.lobes[ch.widest()].lobe.quantile(0.75f));
  }
  return r75;
}

float normal_probability_at(const ProbeOptions& o, float r75, float curvature) {
  if (!o.adaptive_normal_probability || !(curvature >= 0)) return o.normal_probability;
  float turn = curvature * r75;
  float pt = std::clamp(std::isfinite(turn) ? turn : 0.5f, 1.0f / 12, 0.5f);
  return 1 - pt;
}

float lobe_probability(const RgbProfile& profile, int c, int k, LobeSampling lobes) {
  const ChannelProfile& ch = profile.channels[c];
  if (k < 0 || k >= int(ch.lobes.size())) return 0;
  if (lobes == LobeSampling::widest) return k == ch.widest() ? 1.0f : 0.0f;
  return ch.lobes[k].weight;
}

namespace {

// The lobes of channel c that the lobe step can choose: one (widest), or every lobe with a
// weight.
uint32_t lobe_choices(const RgbProfile& profile, int c, LobeSampling lobes) {
  if (lobes == LobeSampling::widest) return 1;
  uint32_t n = 0;
  for (const auto& l : profile.channels[c].lobes) n += l.weight > 0 ? 1 : 0;
  return std::max(n, 1u);
}

// `axes_before`: how many axes' leaves come before this axis's in u1 (sample_probe: the
// axis itself; 0 when u1 does not choose the axis).
std::optional<ProbeSegment> sample_probe_leaf(Vec3 xo, const Frame& frame, const RgbProfile& profile, int axis,
                                              float u1, float u2, const ProbeOptions& o, int channel,
                                              uint32_t axes_before);

}  // namespace

std::optional<ProbeSegment> sample_probe(Vec3 xo, const Frame& frame, const RgbProfile& profile, float u1, float u2,
                                         const ProbeOptions& o, int channel) {
  if (profile.active_count() == 0) return std::nullopt;
  double u = std::clamp(double(u1), 0.0, double(kOneMinusEpsilon));

  // Axis: u and v (1 - p_n) / 2 each, n p_n (King et al.: 1/4, 1/4, 1/2), or n alone; u is
  // then rescaled into [0,1).
  int axis = 2;
  if (o.axes != ProbeAxes::normal) {
    double pt = 0.5 * (1.0 - double(o.normal_probability));
    if (u < pt) {
      axis = 0;
      u = rescale(u, 0.0, pt);
    } else if (u < 2 * pt) {
      axis = 1;
      u = rescale(u, pt, pt);
    } else {
      axis = 2;
      u = rescale(u, 2 * pt, 1 - 2 * pt);
    }
  }
  return sample_probe_leaf(xo, frame, profile, axis, float(std::min(u, double(kOneMinusEpsilon))), u2, o, channel,
                           o.axes != ProbeAxes::normal ? uint32_t(axis) : 0);
}

std::optional<ProbeSegment> sample_probe_along(Vec3 xo, const Frame& frame, const RgbProfile& profile, int axis,
                                               float u1, float u2, const ProbeOptions& o, int channel) {
  return sample_probe_leaf(xo, frame, profile, axis, u1, u2, o, channel, 0);
}

namespace {

std::optional<ProbeSegment> sample_probe_leaf(Vec3 xo, const Frame& frame, const RgbProfile& profile, int axis,
                                              float u1, float u2, const ProbeOptions& o, int channel,
                                              uint32_t axes_before) {
  int active = profile.active_count();
  if (active == 0) return std::nullopt;
  ProbeSegment seg;
  seg.axis = axis;
  double u = std::clamp(double(u1), 0.0, double(kOneMinusEpsilon));
  uint32_t leaf = 0;  // the (axis, channel, lobe) leaf of u1 this probe's falls in

  if (o.channels == ProbeChannels::each) {
    // The caller's channel (one probe per active channel).
    if (channel < 0 || channel > 2 || !profile.active(channel)) return std::nullopt;
    seg.channel = channel;
    leaf = axes_before * lobe_choices(profile, channel, o.lobes);
  } else {
    // Channel: by channel_probability, reusing u.
    DERMIS_CHECK(channel < 0);
    const std::array<float, 3> pcs = channel_probabilities(profile);
    double lo = 0, sel_lo = 0, sel_p = 0;
    seg.channel = -1;
    uint32_t before = 0;  // the (channel, lobe) leaves of the channels before the chosen one
    for (int c = 0; c < 3; ++c) {
      double pc = pcs[size_t(c)];
      if (!(pc > 0)) continue;
      if (seg.channel >= 0) before += lobe_choices(profile, seg.channel, o.lobes);
      // the last channel with a probability takes what rounding leaves above the sum
      seg.channel = c;
      sel_lo = lo;
      sel_p = pc;
      if (u < lo + pc) break;
      lo += pc;
    }
    if (seg.channel < 0) return std::nullopt;
    u = rescale(u, sel_lo, sel_p);
    // The leaves of the axes before this one: every channel's with a probability, each.
    uint32_t per_axis = 0;
    if (axes_before > 0)
      for (int c = 0; c < 3; ++c)
        if (pcs[size_t(c)] > 0) per_axis += lobe_choices(profile, c, o.lobes);
    leaf = axes_before * per_axis + before;
  }

  // Lobe: by weight (mis) or the widest, reusing u again.
  const ChannelProfile& ch = profile.channels[seg.channel];
  if (o.lobes == LobeSampling::widest) {
    seg.lobe = ch.widest();
  } else {
    double lo = 0;
    seg.lobe = int(ch.lobes.size()) - 1;  // why: the weights may sum to 1 - epsilon
    for (int k = 0; k < int(ch.lobes.size()); ++k) {
      double w = ch.lobes[k].weight;
      if (u < lo + w || k + 1 == int(ch.lobes.size())) {
        seg.lobe = k;
        u = rescale(u, lo, w);
        break;
      }
      if (w > 0) ++leaf;
      lo += w;
    }
  }
  // Mirrored nesting: u1 is cut into consecutive leaves, one per (axis, channel, lobe) in
  // that order, each rescaled to the radius's number. The odd leaves run backwards (u ->
  // 1 - u: the same density), so that the radius is continuous in u1 across every cut
  // between leaves: two neighbours meet both at r = 0 or both at their largest radius,
  // instead of the largest radius next to 0. The estimate is unchanged in distribution;
  // what changes is how well a low-discrepancy u1 stratifies it: the integrand over u1
  // loses a jump at each cut (bench/cycles, RESULTS.md step 11: 146 -> 121 spp on the
  // still head, 95 -> 72 on the moving one, for Cycles' 256-spp RMSE).
  if (leaf % 2 == 1) u = std::min(1.0 - u, double(kOneMinusEpsilon));

  // Radius from what is left of u; phi from u2.
  const Lobe& lobe = ch.lobes[seg.lobe].lobe;
  float r = lobe.sample_radius(float(u));
  float rmax = probe_sphere_radius(profile, seg.channel, o);
  float h2 = rmax * rmax - r * r;
  if (!(h2 > 0)) return std::nullopt;
  float h = std::sqrt(h2);
  float phi = 2 * kPi * u2;
  Vec3 a1, a2;
  disk_axes(frame, seg.axis, a1, a2);
  Vec3 p = xo + (a1 * std::cos(phi) + a2 * std::sin(phi)) * r;
  Vec3 dir = frame_axis(frame, seg.axis);
  seg.start = p + dir * h;
  seg.end = p - dir * h;
  seg.radius = r;
  return seg;
}

}  // namespace

float probe_disk_density(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, int axis,
                         const ProbeOptions& o, int channel) {
  Projected p = project(xo, frame, xi);
  if (!inside_sphere(p, probe_sphere_radius(profile, channel, o))) return 0;
  float r = std::sqrt(p.r2[axis]);
  float sum = 0;
  const std::array<float, 3> pcs = strategy_channel_probabilities(profile, o, channel);
  for (int c = 0; c < 3; ++c) {
    float pc = pcs[size_t(c)];
    if (pc == 0) continue;
    const ChannelProfile& ch = profile.channels[c];
    float lobes = 0;
    for (int k = 0; k < int(ch.lobes.size()); ++k) {
      float pk = lobe_probability(profile, c, k, o.lobes);
      if (pk > 0) lobes += pk * ch.lobes[k].lobe.pdf_disk(r);
    }
    sum += pc * lobes;
  }
  return sum;
}

namespace {
// probe_pdf of the projected point p.
float projected_pdf(const Frame& frame, const RgbProfile& profile, const Projected& p, Vec3 ni, const ProbeOptions& o,
                    int channel) {
  if (!inside_sphere(p, probe_sphere_radius(profile, channel, o))) return 0;
  float pdf = 0;
  for_each_strategy(frame, profile, p, ni, o, channel, [&](int, int, int, float term) { pdf += term; });
  return pdf;
}
}  // namespace

float probe_pdf(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, Vec3 ni, const ProbeOptions& o,
                int channel) {
  return projected_pdf(frame, profile, project(xo, frame, xi), ni, o, channel);
}

float probe_hit_weight(Vec3 xo, const Frame& frame, const RgbProfile& profile, const ProbeSegment& s, Vec3 xi, Vec3 ni,
                       const ProbeOptions& o) {
  Projected p = project(xo, frame, xi);
  if (!inside_sphere(p, probe_sphere_radius(profile, s.channel, o))) return 0;
  double sum = 0, sum2 = 0, own = 0;
  for_each_strategy(frame, profile, p, ni, o, s.channel, [&](int a, int c, int k, float term) {
    sum += term;
    sum2 += double(term) * term;
    if (a == s.axis && c == s.channel && k == s.lobe) own = term;
  });
  double w = 0;
  if (o.heuristic == MisHeuristic::balance)
    w = sum > 0 ? 1 / sum : 0;
  else
    w = sum2 > 0 ? own / sum2 : 0;
  // why: a density that underflows would make 1/pdf inf; such a hit cannot carry weight.
  return std::isfinite(w) ? float(w) : 0.0f;
}

float probe_all_channels_weight(Vec3 xo, const Frame& frame, const RgbProfile& profile, Vec3 xi, Vec3 ni,
                                const ProbeOptions& o) {
  DERMIS_CHECK(o.channels == ProbeChannels::each);
  const Projected p = project(xo, frame, xi);
  double sum = 0;
  for (int c = 0; c < 3; ++c)
    if (profile.active(c)) sum += projected_pdf(frame, profile, p, ni, o, c);
  double w = sum > 0 ? 1 / sum : 0;
  return std::isfinite(w) ? float(w) : 0.0f;
}

bool WeightedReservoir::add(int index, float weight) {
  if (!(weight > 0) || !std::isfinite(weight)) return false;
  total_ += weight;
  double p = weight / total_;
  if (u_ < p) {
    selected_ = index;
    selected_weight_ = weight;
    u_ = std::min(u_ / p, double(kOneMinusEpsilon));
    return true;
  }
  u_ = std::clamp((u_ - p) / (1 - p), 0.0, double(kOneMinusEpsilon));
  return false;
}

std::optional<HitChoice> choose_hit(std::span<const float> weights, float u) {
  WeightedReservoir r(u);
  for (int i = 0; i < int(weights.size()); ++i) r.add(i, weights[i]);
  if (r.selected() < 0) return std::nullopt;
  return HitChoice{r.selected(), r.probability()};
}

}  // namespace dermis
