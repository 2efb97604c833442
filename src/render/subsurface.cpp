#include "src/render/subsurface.h"

#include <cmath>
#include <limits>
#include <vector>

#include "src/core/sampling.h"
#include "src/render/direct_light.h"
#include "src/render/hit_point.h"
#include "src/render/render_scene.h"
#include "src/render/subsurface_hits.h"
#include "src/render/subsurface_reference.h"

namespace dermis {

namespace {

/// The exit lobe at a probe hit: B(cos theta_i) T(cos theta_i) n / pi through the hit
/// material's boundary and coat (T = n = 1 without a coat; n = Material::
/// coat_exit_normalization), sampled by cosine.
struct ExitLobe {
  const SubsurfaceBoundary& b;
  const std::optional<DielectricCoat>& coat;
  float norm;
  /// The probability that the path continues from this hit (its BSDF strategy is taken
  /// that often): the light strategy is weighed against it times the cosine density.
  float p_continue = 1;
  float factor(float mu) const { return mu > 0 ? b.eval(mu) * (coat ? coat->transmittance(mu) * norm : 1.0f) : 0.0f; }
  Rgb eval(Vec3, Vec3 wi) const { return Rgb(factor(wi.z) * kInvPi); }
  float pdf(Vec3, Vec3 wi) const { return p_continue * cosine_hemisphere_pdf(wi.z); }
};

/// The coat's specular reflection (DielectricCoat), as a lobe for next-event estimation.
/// Both of its strategies are taken at every sample (coat_direct, scatter_coat), so the light
/// strategy is weighed against the lobe's own density.
struct CoatLobe {
  const DielectricCoat& coat;
  Rgb eval(Vec3 wo, Vec3 wi) const { return Rgb(coat.eval(wo, wi)); }
  float pdf(Vec3 wo, Vec3 wi) const { return coat.pdf(wo, wi); }
};

/// The light pairs of the coat's next-event estimate: a shifted copy of its own, so that it
/// is not correlated with the first probe hit's, which takes the plain pairs in the same
/// sample.
constexpr uint32_t kCoatLightStream = 0xc0a7u;

/// The coat's reflection of the lights at xo by light sampling, at every sample whichever
/// branch the path takes. Its BSDF strategy is taken at every sample too: on the coat branch
/// by the continuation (whose emission counts p_coat times its weight, scatter_coat), on the
/// subsurface branch by a ray of its own (coat_emission). Taken only on the coat branch and
/// divided by p_coat, a highlight of a bright light came from the few samples that chose
/// the coat, with 1 / p_coat, up to 20, times its value.
Rgb coat_direct(const RenderScene& s, const DielectricCoat& coat, const ShadingPoint& xo, const Frame& frame,
                Vec3 wo_local, BounceSampler& bs, uint64_t& rays) {
  CoatLobe lobe{coat};
  Vec2 u_light = bs.shifted(BounceDim::light, kCoatLightStream);
  float u_pick = bs.shifted(BounceDim::pick, kCoatLightStream).x;
  return sample_direct(s, xo, frame, lobe, wo_local, xo.time, u_pick, u_light, rays);
}

/// Probability of taking the coat's specular branch: its reflectance against what the
/// medium returns through it (as in CoatedDiffuse), kept away from 0 and 1 so that neither
/// branch starves.
float coat_probability(const std::optional<DielectricCoat>& coat, float cos_o, Rgb albedo) {
  if (!coat) return 0;
  float r = coat->reflectance(cos_o);
  float sum = r + (1 - r) * albedo.average();
  return std::clamp(sum > 0 ? r / sum : 1.0f, 0.05f, 0.95f);
}

/// The coat branch's continuation: a direction sampled from the coat's lobe (its light
/// samples are coat_direct's, taken on both branches). The emission it finds counts p_coat
/// times its MIS weight: the branch's 1 / p_coat in the throughput cancels, so that it is the
/// BSDF strategy's estimate of this sample, as coat_emission's is on the other branch.
Scatter scatter_coat(const DielectricCoat& coat, const ShadingPoint& xo, const Frame& frame, Vec3 wo_local,
                     float p_coat, Vec2 u_dir) {
  CoatLobe lobe{coat};
  Scatter out;
  Vec3 wi = coat.sample(wo_local, u_dir);
  float pdf = lobe.pdf(wo_local, wi);
  if (wi.z <= 0 || !(pdf > 0)) return out;
  out.wi = frame.to_world(wi);
  // Into the surface: rejected as next-event estimation rejects it (see sample_direct).
  if (!xo.offset && dot(out.wi, xo.ng) <= 0) return out;
  out.next = true;
  out.p = xo.p_offset;
  out.ng = xo.ng;
  out.n_light = frame.n;
  out.weight = lobe.eval(wo_local, wi) * (wi.z / (pdf * p_coat));
  out.pdf = pdf;
  out.emission_scale = p_coat;
  return out;
}

/// The coat's BSDF strategy on the subsurface branch: a direction from the coat's lobe
/// (`u`, a pair of its own) traced for the emission it reaches, f cos / pdf times it.
Rgb coat_emission(const RenderScene& s, const DielectricCoat& coat, const ShadingPoint& xo, const Frame& frame,
                  Vec3 wo_local, Vec2 u, uint64_t& rays) {
  Vec3 wi = coat.sample(wo_local, u);
  float pdf = coat.pdf(wo_local, wi);
  if (wi.z <= 0 || !(pdf > 0)) return {};
  Vec3 w = frame.to_world(wi);
  if (!xo.offset && dot(w, xo.ng) <= 0) return {};  // as scatter_coat
  float f = coat.eval(wo_local, wi);
  if (!(f > 0)) return {};
  return emission_along(s, xo, frame.n, w, pdf, xo.time, rays) * (f * wi.z / pdf);
}

/// Sets the probes' sampling profile of `c` (ProbeContext::sampling): its profile truncated
/// at the distance from xo to the farthest corner of the set's bounds, which no surface of
/// the set is beyond at any time. Where a profile is wider than its object (a small candle
/// of wax), the radii it would sample beyond that find nothing; every probe is now drawn
/// where the set can be.
void set_sampling_profile(ProbeContext& c) {
  c.sampling = &c.profile;
  const float reach = probe_reach(c.s, c.m, c.xo.p);
  if (!(reach < c.profile.rmax())) return;
  c.truncated = c.profile.truncated(reach);
  c.sampling = &c.truncated;
}

/// Trace one probe against the set's surfaces at the ray's time; append every hit with its
/// weight to `out`.
void trace_probe(const ProbeContext& c, const ProbeSegment& seg, uint32_t probe_index, std::vector<ProbeHit>& out,
                 uint64_t& rays) {
  Vec3 d = seg.end - seg.start;
  float len = length(d);
  if (!(len > 0)) return;
  Ray r{seg.start, d / len, 0, len, c.xo.time};
  static thread_local std::vector<Hit> hits;
  c.s.accel.probe(c.m.subsurface.set, r, hits);
  ++rays;
  uint32_t along = 0;  // hits of this probe kept so far
  for (const Hit& h : hits) {
    // The exit faces out on the side the path entered from (in the mesh's orientation).
    ShadingPoint sp = make_probe_point(c.s, h, r, c.xo.side, c.cone_width);
    const Material& mi = c.s.material(sp.object);
    // why: probe scenes hold only subsurface objects of the set; anything else is a bug.
    if (!mi.is_subsurface()) continue;
    float w = probe_hit_weight(c.xo.p, c.frame, *c.sampling, seg, sp.p, sp.ng, c.options);
    if (c.m.subsurface.test.radial_disk_weight) w *= radial_disk_factor(c.xo.p, sp.p, seg);
    if (!(w > 0)) continue;
    const size_t before = out.size();
    const uint32_t stream = probe_index * ProbeHit::kHitStreams + along;
    if (c.options.channels == ProbeChannels::each)
      add_entry(c, sp, mi, length(c.xo.p - sp.p), w, stream, out, seg.channel,
                probe_all_channels_weight(c.xo.p, c.frame, *c.sampling, sp.p, sp.ng, c.options));
    else
      add_entry(c, sp, mi, length(c.xo.p - sp.p), w, stream, out);
    if (out.size() > before) along = std::min(along + 1, ProbeHit::kHitStreams - 1);
  }
}

/// Every hit of this sample's probe(s): one probe, or one along each axis (split); with
/// `each` channels, that for every active channel.
void sample_probes(const ProbeContext& c, BounceSampler& bs, std::vector<ProbeHit>& hits, uint64_t& rays) {
  hits.clear();
  const ProbeOptions& o = c.options;
  const bool each = o.channels == ProbeChannels::each;
  // One pass with the channel chosen by the probe (mis), or one per active channel (each),
  // the first active channel's with the plain pairs and the others' with digitally shifted
  // copies (a shift common to the pixel's samples: each channel's probes stay stratified
  // across them).
  uint32_t probe_index = 0;
  for (int ch = each ? 0 : -1; ch < (each ? 3 : 0); ++ch) {
    if (each && !c.profile.active(ch)) continue;
    const uint32_t copy = each ? uint32_t(ch) * 4 : 0;  // copies 0-2 of channel 0, 4-6 of 1, 8-10 of 2
    auto pair = [&](uint32_t k) {
      if (copy + k != 0) return bs.shifted(BounceDim::probe, copy + k);
      Vec2 u = bs.get(BounceDim::probe);
      u.x = first_probe_x(c, u.x);
      return u;
    };
    if (o.axes != ProbeAxes::split) {
      Vec2 u = pair(0);
      if (auto seg = sample_probe(c.xo.p, c.frame, *c.sampling, u.x, u.y, o, ch))
        trace_probe(c, *seg, probe_index, hits, rays);
      ++probe_index;
      continue;
    }
    // One probe along each axis, the normal first (the channel's plain pair; its hits take the
    // light pairs of the pass's first probe); the tangent axes take shifted copies.
    const int order[3] = {2, 0, 1};
    for (uint32_t k = 0; k < 3; ++k, ++probe_index) {
      int a = order[k];
      Vec2 ua = pair(a == 2 ? 0 : uint32_t(1 + a));
      if (auto seg = sample_probe_along(c.xo.p, c.frame, *c.sampling, a, ua.x, ua.y, o, ch))
        trace_probe(c, *seg, probe_index, hits, rays);
    }
  }
}

/// The shading frame at a probe hit: its own material's bumped normal.
Frame exit_frame(const ProbeHit& h) {
  return Frame::from_normal_tangent(h.exit_known ? h.exit_normal : h.material->shading_normal(h.sp), h.sp.dpdu);
}

/// A probe hit's coat (its own material's, at its own UVs) and the exit lobe's normalization
/// under it.
struct ExitCoat {
  std::optional<DielectricCoat> coat;
  float normalization = 1;
};
ExitCoat exit_coat_of(const ProbeHit& h) {
  ExitCoat c{h.exit_known ? h.material->subsurface_coat_at(h.exit_roughness)
                          : h.material->subsurface_coat(h.sp.texture())};
  c.normalization = h.material->coat_exit_normalization(c.coat);
  return c;
}

}  // namespace

void add_entry(const ProbeContext& c, const ShadingPoint& sp, const Material& mi, float r, float inv_density,
               uint32_t stream, std::vector<ProbeHit>& out, int channel, float continuation_inv_density) {
  const Rgb shape = c.profile.shape(r);
  if (shape.is_black()) return;  // every weight below would be 0
  // The hit's albedo (for the blur), and with every hit shaded its bumped normal and coat
  // roughness, which its light sample needs: looked up together (Material::inputs_at).
  const bool blur = c.m.subsurface.albedo_blur > 0;
  const bool exits = c.options.hits == ProbeHits::all;
  const unsigned wanted = (blur ? Material::kAlbedo : 0u) | (exits ? Material::kNormal | Material::kRoughness : 0u);
  const Material::PointInputs in = wanted ? mi.inputs_at(sp, wanted) : Material::PointInputs{};
  Rgb base = c.m.blended_albedo(c.albedo, blur ? in.albedo : c.albedo) * shape;
  Rgb weight = base * inv_density;
  Rgb continuation = weight;
  if (channel >= 0) {
    for (int k = 0; k < 3; ++k)
      if (k != channel) weight[k] = 0;
    continuation = base * continuation_inv_density;
  }
  if (!weight.is_finite() || !continuation.is_finite() || (weight.is_black() && continuation.is_black())) return;
  out.push_back({sp, &mi, weight, continuation, stream, exits, in.normal, in.roughness});
}

float probe_reach(const RenderScene& s, const Material& m, Vec3 xo) {
  Vec3 lo, hi;
  if (!s.accel.probe_set_bounds(m.subsurface.set, lo, hi)) return std::numeric_limits<float>::infinity();
  Vec3 far = vmax(xo - lo, hi - xo);
  // why the margin: hit points are interpolated from the triangles' corners in float.
  return length(far) * (1 + 1e-3f) + 1e-6f * (length(lo) + length(hi));
}

Scatter scatter_subsurface(const RenderScene& s, const Material& m, const ShadingPoint& xo,
                           const Material::PointInputs& in, const Frame& frame, Vec3 wo_local, float cone_width,
                           BounceSampler& bs, uint64_t& rays) {
  Vec2 u_branch = bs.get(BounceDim::branch);  // y: which hit continues
  TextureContext ctx = xo.texture();
  const Rgb albedo = in.albedo;
  std::optional<DielectricCoat> coat = m.subsurface_coat_at(in.roughness);
  float p_coat = coat_probability(coat, wo_local.z, albedo);
  Rgb coat_light = coat ? coat_direct(s, *coat, xo, frame, wo_local, bs, rays) : Rgb{};
  // Coat or subsurface: nested in the probe pair's x, the coat below p_coat (its direction
  // from that part rescaled, and y), the probes above it (ProbeContext::u1_lo). With a number
  // of its own, the branch's choice was stratified apart from the probe, and its product
  // with what the probe found converged at the Monte Carlo rate (bench/cycles/RESULTS.md
  // step 11: examples/04_subsurface's marble -22 %, 06_painted_head -15 %).
  const Vec2 u_probe = bs.get(BounceDim::probe);
  if (u_probe.x < p_coat) {
    Scatter sc =
        scatter_coat(*coat, xo, frame, wo_local, p_coat, {std::min(u_probe.x / p_coat, kOneMinusEpsilon), u_probe.y});
    sc.direct += coat_light;
    sc.surface_direct = coat_light;
    return sc;
  }

  // The coat's BSDF strategy, which the coat branch takes through its continuation.
  if (coat) coat_light += coat_emission(s, *coat, xo, frame, wo_local, bs.get(BounceDim::scatter), rays);
  Scatter out;
  out.direct = coat_light;
  out.surface_direct = coat_light;
  out.subsurface = true;
  // Entry: through the coat (T), the boundary term at wo, the branch probability divided out.
  float entry = m.subsurface.boundary.eval(wo_local.z) * (coat ? coat->transmittance(wo_local.z) : 1.0f) / (1 - p_coat);
  ProbeContext c{s, m, xo, Frame::from_normal_tangent(xo.ns, xo.dpdu), m.profile_at(ctx, albedo), albedo, cone_width,
                 m.subsurface.options, p_coat, nullptr, {}};
  if (c.options.adaptive_normal_probability)
    c.options.normal_probability = normal_probability_at(c.options, m.profile_r75_of(c.profile),
                                                         s.accel.curvature(xo.object, xo.prim, xo.time));
  set_sampling_profile(c);
  static thread_local std::vector<ProbeHit> hits;
  if (m.subsurface.estimator == SubsurfaceEstimator::reference)
    sample_reference_hits(c, bs, hits);
  else
    sample_probes(c, bs, hits, rays);
  if (hits.empty()) return out;

  // The hits that take a light sample: all of them, or one by a weighted reservoir with its
  // probability divided out (with `each` channels one per channel, among that channel's
  // hits: each hit's weight holds its own channel alone).
  const bool each = m.subsurface.options.channels == ProbeChannels::each;
  struct Shaded {
    size_t i;
    float scale;
    uint32_t stream;
  };
  static thread_local std::vector<Shaded> shaded;
  shaded.clear();
  static thread_local std::vector<float> lum;
  lum.resize(hits.size());
  Vec2 u_pick = bs.get(BounceDim::pick);
  if (m.subsurface.options.hits == ProbeHits::one) {
    for (int ch = each ? 0 : -1; ch < (each ? 3 : 0); ++ch) {
      for (size_t i = 0; i < hits.size(); ++i)
        lum[i] = std::max(ch < 0 ? hits[i].weight.max_component() : hits[i].weight[ch], 0.0f);
      float u = ch <= 0 ? u_pick.y : bs.shifted(BounceDim::pick, uint32_t(ch) * ProbeHit::kHitStreams).y;
      if (auto choice = choose_hit(lum, u)) {
        // The plain light pairs for mis; per channel, those of its probe's first hit.
        uint32_t stream = ch < 0 ? 0 : hits[size_t(choice->index)].stream / ProbeHit::kHitStreams * ProbeHit::kHitStreams;
        shaded.push_back({size_t(choice->index), 1 / choice->probability, stream});
      }
    }
    // why not with `each`: a hit may carry the continuation's weight with none of its
    // own channel's (on its sphere's rim); the continuation below still takes it.
    if (shaded.empty() && !each) return out;
  } else {
    for (size_t i = 0; i < hits.size(); ++i) shaded.push_back({i, 1.0f, hits[i].stream});
  }
  // Next-event estimation at every shaded hit through its exit lobe. The light pairs are the
  // probe pair's joint partners (one 4D net with it): the estimate multiplies a hit weight
  // that the probe numbers decide by a light sample, and with independently padded pairs
  // that product's interaction converged as plain Monte Carlo (measured on bench/cycles'
  // head: object RMSE at 256 spp -6 %, the same with the continuation below).
  Vec2 u_light0 = bs.joint(BounceDim::probe, 1, 0);
  // Which hit the path continues from is chosen in proportion to these (below). With every
  // hit shaded, a hit's light sample is taken at every sample but its BSDF strategy (the
  // continuation's emission) only when it is the one continued: both strategies are weighed
  // with that probability in the BSDF strategy's density (Veach's one-sample model for it,
  // as the coat's branch once was). Weighed as if each hit continued, the light at an exit
  // came in good part from the one continued hit's direction, divided by its probability.
  const bool continue_any = each || m.subsurface.options.hits == ProbeHits::all;
  const bool one_sample_mis = m.subsurface.options.hits == ProbeHits::all;
  double lum_sum = 0;
  if (continue_any)
    for (size_t i = 0; i < hits.size(); ++i) {
      lum[i] = std::max(each ? hits[i].continuation.max_component() : hits[i].weight.max_component(), 0.0f);
      if (lum[i] > 0 && std::isfinite(lum[i])) lum_sum += lum[i];
    }
  auto p_continue = [&](size_t i) {
    if (!one_sample_mis || !(lum_sum > 0) || !(lum[i] > 0) || !std::isfinite(lum[i])) return 1.0f;
    return float(double(lum[i]) / lum_sum);
  };
  // why kept: the hit the path continues from is one of these; its bumped frame and its
  // coat are not made twice (nor, with one hit shaded, where add_entry did not look them
  // up, its bump and roughness).
  struct ExitAt {
    Frame frame;
    std::optional<ExitCoat> coat;  ///< looked up for the hits that take a light sample
  };
  static thread_local std::vector<ExitAt> exits;
  exits.clear();
  // why a loop of its own: with one hit shaded the lookups one after another, not each
  // between two shadow rays, keep the texture code and its tiles hot.
  for (const Shaded& sh : shaded) {
    const ProbeHit& h = hits[sh.i];
    ExitAt& e = exits.emplace_back();
    e.frame = exit_frame(h);
    if (!h.weight.is_black()) e.coat = exit_coat_of(h);
  }
  for (size_t q = 0; q < shaded.size(); ++q) {
    const Shaded& sh = shaded[q];
    const ProbeHit& h = hits[sh.i];
    // Later hits: digitally shifted copies of the same low-discrepancy pairs, each as
    // stratified over the pixel's samples as the first hit's (hashed numbers were not),
    // one copy per (probe, place along it): ProbeHit::stream. One chosen hit: the plain pair.
    const uint32_t k = sh.stream;
    Vec2 u_light = k == 0 ? u_light0 : bs.joint(BounceDim::probe, 1, k);
    // The light's choice too (the net's dimension 7): on examples/05_moving_skin, three
    // lights, it was 13 % of a sample's variance at the head's points, as a padded number.
    float u_light_pick = exit_light_pick(bs, k);
    if (h.weight.is_black()) continue;
    const ExitAt& e = exits[q];
    ExitLobe exit{h.material->subsurface.boundary, e.coat->coat, e.coat->normalization, p_continue(sh.i)};
    // The exit lobe does not depend on wo; (0,0,1) stands in for it.
    Rgb d = sample_direct(s, h.sp, e.frame, exit, {0, 0, 1}, xo.time, u_light_pick, u_light, rays);
    out.direct += d * h.weight * (sh.scale * entry);
  }
  // Continue from one hit chosen in proportion to its weight (no path splitting): among all
  // hits (with `each` channels by their every-channel weight), or the one shaded hit.
  size_t j = shaded.empty() ? 0 : shaded.front().i;
  float pj = 1;
  float cont_scale = 1;
  if (continue_any) {
    auto choice = choose_hit(lum, u_branch.y);
    if (!choice) return out;
    j = size_t(choice->index);
    pj = choice->probability;
  } else {
    cont_scale = shaded.front().scale;
  }
  const ProbeHit& hj = hits[j];
  const ExitAt* known = nullptr;
  for (size_t q = 0; q < shaded.size() && !known; ++q)
    if (shaded[q].i == j) known = &exits[q];
  const Frame fj = known ? known->frame : exit_frame(hj);
  // The continuation's direction: the probe's third joint pair (see the light pairs above).
  Vec3 wi = square_to_cosine_hemisphere(bs.joint(BounceDim::probe, 2, 0));
  if (wi.z <= 0) return out;
  out.next = true;
  out.p = hj.sp.p_offset;
  out.ng = dot(hj.sp.ng, hj.sp.ns) >= 0 ? hj.sp.ng : -hj.sp.ng;
  out.wi = fj.to_world(wi);
  out.n_light = fj.n;
  if (!hj.sp.offset && dot(out.wi, out.ng) <= 0) {
    out.next = false;
    return out;
  }
  // f cos / pdf of the cosine-sampled exit lobe is its factor B T n.
  const ExitCoat coat_j = known && known->coat ? *known->coat : exit_coat_of(hj);
  ExitLobe exit{hj.material->subsurface.boundary, coat_j.coat, coat_j.normalization};
  out.weight = hj.continuation * (cont_scale * entry * exit.factor(wi.z) / pj);
  out.pdf = p_continue(j) * cosine_hemisphere_pdf(wi.z);
  return out;
}

}  // namespace dermis
