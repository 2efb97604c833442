// Variance decomposition of the subsurface estimator (the disk probes of King, Kulla, Conty,
// Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013, as src/render/subsurface.cpp combines
// them) at camera hits on the subsurface objects of a shot, e.g. bench/cycles' head:
//
//   bench_sss_variance SHOT.json [--pixels N] [--outer K] [--inner M] [--real N] [--threads N]
//                                [--seed S] [--frame F] [--quick] [--convergence]
//
// One camera sample's first-bounce subsurface estimate at a fixed shading point xo is
//   F = e * ( sum_i a_i D_i + (a_J / p_J) I_J )
// with e the entry factor, a_i = R(|xo - x_i|) * MIS weight of probe hit i (per channel), D_i the
// exit's next-event estimate, I_J the exit's continuation (the rest of the path) from one hit J
// chosen with p_J proportional to max(a_J). Its variance splits by the law of total variance,
// each term estimated by replacing a random component by its expectation (M inner samples) while
// keeping the others:
//   Var F = Var_P E[F | P]                 probe P: (axis, channel, lobe, radius, angle) and hits
//         + E_P sum_i e^2 a_i^2 Var D_i     exit direct, split into its light choice and the rest
//         + E_P sum_j e^2 a_j^2/p_j Var I_j exit indirect
//         + E_P Var_J E[a_J/p_J I_J | P]    choice of the continued hit
// and Var_P E[F | P] splits again over the channel and the axis of the probe (between-group
// variances of the outer samples grouped by the strategy the probe reports).
//
// The outer loop draws probes with the same functions as the integrator (sample_probe,
// Accel::probe, probe_hit_weight, RgbProfile::eval), the exit direct light is the integrator's
// own sample_direct, and the continuation is trace_path on a copy of the scene whose subsurface
// materials are Lambertian (what the integrator shades after the first bounce) with the depth
// limits shifted by one. The glue between them mirrors scatter_subsurface; to catch drift, the
// same pixels are also rendered through trace_path itself and the model's mean and variance
// are printed next to the integrator's (they must agree within their standard errors).
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "shading/bssrdf/probe.h"
#include "src/core/error.h"
#include "src/core/hash.h"
#include "src/core/sampler.h"
#include "src/core/sampling.h"
#include "src/io/image_input.h"
#include "src/render/direct_light.h"
#include "src/render/film.h"
#include "src/render/hit_point.h"
#include "src/render/integrator.h"
#include "src/render/renderer.h"
#include "src/render/subsurface.h"
#include "src/scene/shot.h"

using namespace dermis;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
using D3 = std::array<double, 3>;

struct Options {
  std::string shot;
  int pixels = 96;  // shading points (camera hits on subsurface objects)
  int outer = 512;  // probes per shading point
  int inner = 32;   // exit samples per probe hit (direct and continuation each)
  int real = 2048;  // integrator samples per shading point (fixed ray and jittered)
  int threads = 0;
  uint64_t seed = 1;
  int frame = 1;
  int light_strata = 8;      // strata of the light-pick number for the light-choice split
  bool convergence = false;  // also measure the integrator's variance of n-sample means
};

/// Running mean and central moments (Welford), for a mean, a variance and the variance's
/// standard error from the fourth moment.
struct Moments {
  double n = 0, mean = 0, m2 = 0, m3 = 0, m4 = 0;
  void add(double x) {
    double n1 = n;
    n += 1;
    double d = x - mean, dn = d / n, dn2 = dn * dn, t = d * dn * n1;
    mean += dn;
    m4 += t * dn2 * (n * n - 3 * n + 3) + 6 * dn2 * m2 - 4 * dn * m3;
    m3 += t * dn * (n - 2) - 3 * dn * m2;
    m2 += t;
  }
  double var() const { return n > 1 ? m2 / (n - 1) : 0; }
  /// Standard error of var(): sqrt((mu4 - sigma^4) / n).
  double var_se() const {
    if (n < 2) return 0;
    double s2 = m2 / n, mu4 = m4 / n;
    return std::sqrt(std::max(mu4 - s2 * s2, 0.0) / n);
  }
};

/// The exit lobe of scatter_subsurface without a coat: B(cos theta_i) / pi, cosine-sampled.
struct ExitLobe {
  const SubsurfaceBoundary& b;
  float p_continue = 1;  // the hit's probability of being continued (one-sample MIS, as there)
  float factor(float mu) const { return mu > 0 ? b.eval(mu) : 0.0f; }
  Rgb eval(Vec3, Vec3 wi) const { return Rgb(factor(wi.z) * kInvPi); }
  float pdf(Vec3, Vec3 wi) const { return p_continue * cosine_hemisphere_pdf(wi.z); }
};

struct ProbeHit {
  ShadingPoint sp;
  const Material* material = nullptr;
  Frame frame;  // the exit's shading frame (its own material's shading normal)
  Rgb a;        // A(xo, xi) R(r) times the hit's MIS weight, per channel
};

/// The shading point of a camera hit, set up as trace_path and scatter_subsurface do at
/// depth 0.
struct CameraHit {
  ShadingPoint sp;
  const Material* m = nullptr;
  Frame frame;        // shading frame (shading normal)
  Frame probe_frame;  // the probe disks' frame (smooth normal)
  Vec3 wo_local;
  RgbProfile profile;
  RgbProfile sampling;  // the probes' (profile truncated at the set's reach, as the integrator)
  Rgb albedo;
  float cone = 0;
  float entry = 1;
  ProbeOptions options;  // the material's, with p_n resolved at this point (as the integrator)
};

struct Scenes {
  const RenderScene* s = nullptr;     // the shot
  const RenderScene* lamb = nullptr;  // subsurface materials as Lambertian, depth limits - 1
};

/// The probe's hits, with the weights scatter_subsurface gives them.
void trace_probe(const RenderScene& s, const CameraHit& x, const ProbeSegment& seg, std::vector<ProbeHit>& out) {
  Vec3 d = seg.end - seg.start;
  float len = length(d);
  if (!(len > 0)) return;
  Ray r{seg.start, d / len, 0, len, x.sp.time};
  std::vector<Hit> hits;
  s.accel.probe(x.m->subsurface.set, r, hits);
  for (const Hit& h : hits) {
    ShadingPoint sp = make_probe_point(s, h, r, x.sp.side, x.cone);
    const Material& mi = s.material(sp.object);
    if (!mi.is_subsurface()) continue;
    float w = probe_hit_weight(x.sp.p, x.probe_frame, x.sampling, seg, sp.p, sp.ng, x.options);
    if (!(w > 0)) continue;
    Rgb a = x.m->blended_albedo(x.albedo, mi.albedo_at(sp.texture())) * x.profile.shape(length(x.sp.p - sp.p)) * w;
    if (a.is_black() || !a.is_finite()) continue;
    out.push_back({sp, &mi, Frame::from_normal_tangent(mi.shading_normal(sp), sp.dpdu), a});
  }
}

/// Radiance brought back along the continuation ray from exit point p: the first segment's
/// emission weighted against the exit's next-event estimate as trace_path weighs it (the
/// light sampler's probability of the light at p with the exit lobe's normal n_light, and
/// the scene's heuristic), and beyond a surface hit the integrator's own trace_path on the
/// Lambertian copy of the scene.
Rgb continuation(const Scenes& sc, Vec3 p, Vec3 ng, Vec3 n_light, Vec3 wi, float pdf, float time, Sampler& sampler) {
  const RenderScene& s = *sc.s;
  Ray ray{offset_ray_origin(p, ng, wi), wi, 0.0f, kInf, time};
  auto hit = s.accel.intersect(ray);
  float t = hit ? hit->t : kInf;
  int light = -1;
  Rgb Le;
  Ray r = ray;
  r.tmax = t;
  for (size_t i = 0; i < s.lights.size(); ++i) {
    if (!s.lights[i].is_area()) continue;
    Rgb l;
    if (auto tl = s.lights[i].intersect(r, l)) {
      t = *tl;
      r.tmax = t;
      light = int(i);
      Le = l;
    }
  }
  // The integrator's weight (the light sampler's pmf: with a uniform 1/N here, the model's
  // first version, the weights of the two strategies no longer summed to one wherever the
  // sampler prefers a light; on examples/04's large backlight the model's mean came out 15 %
  // high).
  if (light >= 0) return Le * bsdf_strategy_weight(s, p, n_light, pdf, light, wi, t);
  if (!hit) return infinite_emission_weighted(s, p, n_light, pdf, wi);
  PathResult pr = trace_path(*sc.lamb, ray, sampler);
  return pr.L.is_finite() ? pr.L : Rgb{};
}

/// What one shading point gives: the integrator's figures, the model's components, and the
/// samples of the weight distributions (normalised by their means at this point).
struct PixelResult {
  bool valid = false;
  D3 real_mean{}, real_var{}, real_var_se{}, jitter_var{};
  D3 model_mean{}, model_mean_se{}, one_var{}, one_var_se{};
  D3 v_channel{}, v_axis{}, v_probe{}, v_direct_pick{}, v_direct{}, v_indirect{}, v_choice{};
  double hits_per_probe = 0, empty_probes = 0;
  std::array<std::vector<float>, 3> real_w, probe_w, cont_w;
};

/// The camera ray through the pixel centre at mid-shutter and its shading point, set up as
/// trace_path and scatter_subsurface do at depth 0; false when it does not hit a subsurface
/// object.
bool shading_point(const RenderScene& s, int px, int py, Ray& cam, CameraHit& x) {
  cam = s.camera->generate_ray({float(px) + 0.5f, float(py) + 0.5f}, {0.5f, 0.5f}, 0.5f);
  auto hit = s.accel.intersect(cam);
  if (!hit) return false;
  x.cone = footprint_spread(s) * hit->t;
  x.sp = make_shading_point(s, *hit, cam, x.cone);
  x.m = &s.material(x.sp.object);
  if (!x.m->is_subsurface()) return false;
  Vec3 wo = -cam.d;
  Vec3 n = x.m->shading_normal(x.sp);
  if (dot(n, wo) <= 0) n = x.sp.ns;
  x.frame = Frame::from_normal_tangent(n, x.sp.dpdu);
  x.probe_frame = Frame::from_normal_tangent(x.sp.ns, x.sp.dpdu);
  x.wo_local = x.frame.to_local(wo);
  TextureContext ctx = x.sp.texture();
  x.albedo = x.m->albedo_at(ctx);
  x.profile = x.m->profile_at(ctx, x.albedo);
  const float reach = probe_reach(s, *x.m, x.sp.p);
  x.sampling = reach < x.profile.rmax() ? x.profile.truncated(reach) : x.profile;
  x.options = x.m->subsurface.options;
  if (x.options.adaptive_normal_probability)
    x.options.normal_probability =
        normal_probability_at(x.options, x.m->profile_r75_of(x.profile),
                              s.accel.curvature(x.sp.object, x.sp.prim, x.sp.time));
  if (x.options.channels != ProbeChannels::mis)
    throw std::runtime_error("bench_sss_variance models probe_channels \"mis\" only");
  x.entry = x.m->subsurface.boundary.eval(x.wo_local.z);
  return true;
}

/// The integrator's own samples: trace_path on the fixed ray, then camera samples drawn as
/// render_pixel draws them (filter offset, lens, shutter time).
void integrator_samples(const RenderScene& s, const Options& o, uint64_t key, int px, int py, const Ray& cam,
                        PixelResult& res) {
  std::array<Moments, 3> real, jit;
  std::vector<Rgb> samples;
  samples.reserve(size_t(o.real));
  PixelKeys keys(key, px, py);
  for (int i = 0; i < o.real; ++i) {
    Sampler sm(keys, uint32_t(i));
    PathResult r = trace_path(s, cam, sm);
    Rgb L = r.L.is_finite() ? r.L : Rgb{};
    for (int c = 0; c < 3; ++c) real[c].add(L[c]);
    samples.push_back(L);
  }
  FilterSampler filter(s.settings.filter, s.settings.filter_width);
  PixelKeys jkeys(key ^ 0x6a09e667f3bcc909ULL, px, py);
  for (int i = 0; i < o.real; ++i) {
    Sampler sm(jkeys, uint32_t(i));
    Vec2 off = filter.sample(sm.next_2d());
    Vec2 u_lens = s.camera->has_lens() ? sm.next_2d() : Vec2{0.5f, 0.5f};
    sm.set_dimension(2);
    float u_time = s.camera->blurs() ? sm.next_2d().x : 0.5f;
    Ray ray = s.camera->generate_ray({float(px) + 0.5f + off.x, float(py) + 0.5f + off.y}, u_lens, u_time);
    PathResult r = trace_path(s, ray, sm);
    Rgb L = r.L.is_finite() ? r.L : Rgb{};
    for (int c = 0; c < 3; ++c) jit[c].add(L[c]);
  }
  for (int c = 0; c < 3; ++c) {
    res.real_mean[c] = real[c].mean;
    res.real_var[c] = real[c].var();
    res.real_var_se[c] = real[c].var_se();
    res.jitter_var[c] = jit[c].var();
    if (real[c].mean > 0)
      for (const Rgb& L : samples) res.real_w[c].push_back(float(L[c] / real[c].mean));
  }
}

/// One outer sample (one probe): the conditional mean G = E[F | P] estimated from M inner
/// exit samples per hit, the variance terms given P, and the one-sample estimate F.
struct Outer {
  D3 G{}, noise{}, dir{}, pick{}, ind{}, cho{}, one{};
  int channel = 0, axis = 0;
  size_t hits = 0;
  bool continued = false;
  Rgb cont_weight;   // a_J / p_J of the continued hit
  Rgb probe_weight;  // sum_i a_i
};

/// Per-hit inner statistics, per channel.
struct HitStats {
  D3 mD{}, sD{}, vPick{}, mI{}, sI{};
  Rgb d_first, i_first;
};

HitStats exit_samples(const Scenes& sc, const CameraHit& x, const ProbeHit& h, double p, const Options& o, uint64_t key,
                      int px, int py, int k, size_t i, Pcg32& rng) {
  const RenderScene& s = *sc.s;
  const int M = std::max(o.inner, 2), S = std::max(1, std::min(o.light_strata, M));
  const float entry = x.entry;
  const Frame& fi = h.frame;
  // With every hit shaded, the light strategy is weighed against the continuation's density
  // times the hit's probability of being continued (scatter_subsurface); `one` continues
  // from its one shaded hit.
  const float p_continue = x.options.hits == ProbeHits::all ? float(p) : 1.0f;
  ExitLobe lobe{h.material->subsurface.boundary, p_continue};
  HitStats hs;
  // Direct light through sample_direct, the light-pick number stratified in S strata so that
  // the light choice's share can be split off (between-strata variance).
  std::array<Moments, 3> dm, im;
  std::vector<std::array<Moments, 3>> strata(static_cast<size_t>(S));
  uint64_t rays = 0;
  // The one-sample estimate takes the inner sample j_one (its stratum uniformly distributed).
  const int j_one = std::min(M - 1, int(rng.uniform() * float(M)));
  for (int j = 0; j < M; ++j) {
    int st = j % S;
    float u_pick = (float(st) + rng.uniform()) / float(S);
    Vec2 u_light{rng.uniform(), rng.uniform()};
    Rgb d = sample_direct(s, h.sp, fi, lobe, {0, 0, 1}, x.sp.time, u_pick, u_light, rays);
    if (!d.is_finite()) d = {};
    if (j == j_one) hs.d_first = d;
    for (int c = 0; c < 3; ++c) {
      dm[c].add(d[c]);
      strata[size_t(st)][c].add(d[c]);
    }
  }
  // Continuation: the cosine-sampled exit direction of scatter_subsurface, then the path.
  Vec3 ngi = dot(h.sp.ng, h.sp.ns) >= 0 ? h.sp.ng : -h.sp.ng;
  const bool rr = s.settings.rr_depth <= 1;  // roulette already after the subsurface event
  for (int j = 0; j < M; ++j) {
    Vec3 wl = square_to_cosine_hemisphere({rng.uniform(), rng.uniform()});
    Vec3 wi = fi.to_world(wl);
    Rgb I;
    // Into the surface without a terminator offset: no continuation (as scatter_subsurface).
    if (wl.z > 0 && (h.sp.offset || dot(wi, ngi) > 0)) {
      float B = lobe.factor(wl.z);
      float q = rr ? std::max(0.05f, 1 - (h.a * float(entry * B / p)).max_component()) : 0.0f;
      if (!(rr && rng.uniform() < q)) {
        Sampler sm(hash_values(key, uint32_t(k), uint32_t(i)), px, py, uint32_t(j));
        I = continuation(sc, h.sp.p_offset, ngi, fi.n, wi, p_continue * cosine_hemisphere_pdf(wl.z), x.sp.time, sm) *
            (B / (1 - q));
      }
    }
    if (j == 0) hs.i_first = I;
    for (int c = 0; c < 3; ++c) im[c].add(I[c]);
  }
  for (int c = 0; c < 3; ++c) {
    hs.mD[c] = dm[c].mean;
    hs.sD[c] = dm[c].var();
    hs.mI[c] = im[c].mean;
    hs.sI[c] = im[c].var();
    double between = 0, within = 0;
    for (const auto& stc : strata) {
      between += (stc[c].mean - dm[c].mean) * (stc[c].mean - dm[c].mean) / S;
      within += stc[c].var() / S;
    }
    // Between-strata variance less what the stratum means' own noise adds (ANOVA).
    hs.vPick[c] = std::clamp(between - within * double(S - 1) / double(M), 0.0, hs.sD[c]);
  }
  return hs;
}

Outer outer_sample(const Scenes& sc, const CameraHit& x, const Options& o, uint64_t key, int px, int py, int k,
                   Pcg32& rng) {
  const RenderScene& s = *sc.s;
  Outer out;
  std::vector<ProbeHit> hits;
  std::optional<ProbeSegment> first;
  const ProbeOptions& opt = x.options;
  if (opt.axes == ProbeAxes::split) {
    for (int a = 0; a < 3; ++a) {
      float u1 = rng.uniform(), u2 = rng.uniform();
      auto seg = sample_probe_along(x.sp.p, x.probe_frame, x.sampling, a, u1, u2, opt);
      if (!seg) continue;
      if (a == 2 || !first) first = seg;
      trace_probe(s, x, *seg, hits);
    }
  } else {
    float u1 = rng.uniform(), u2 = rng.uniform();
    first = sample_probe(x.sp.p, x.probe_frame, x.sampling, u1, u2, opt);
    if (first) trace_probe(s, x, *first, hits);
  }
  if (first) {
    out.channel = first->channel;
    out.axis = opt.axes == ProbeAxes::split ? 0 : first->axis;
  }
  out.hits = hits.size();
  if (hits.empty()) return out;
  const bool one = opt.hits == ProbeHits::one;
  const double e = x.entry, e2 = e * e;
  std::vector<float> lum(hits.size());
  double lum_sum = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    lum[i] = std::max(hits[i].a.max_component(), 0.0f);
    lum_sum += lum[i];
    out.probe_weight += hits[i].a;
  }
  // The hit that continues (or, with `one`, the hit shaded) for the one-sample estimate.
  auto choice = choose_hit(lum, rng.uniform());
  const int J = choice ? choice->index : -1;
  D3 cont_sum{}, cont_noise{};
  for (size_t i = 0; i < hits.size(); ++i) {
    const double p = lum[i] / lum_sum;
    if (!(p > 0)) continue;
    HitStats hs = exit_samples(sc, x, hits[i], p, o, key, px, py, k, i, rng);
    const int M = std::max(o.inner, 2);
    for (int c = 0; c < 3; ++c) {
      const double a = hits[i].a[c], mu = hs.mD[c] + hs.mI[c];
      out.G[c] += e * a * mu;
      out.noise[c] += e2 * a * a * (hs.sD[c] + hs.sI[c]) / M;
      const double f = one ? 1 / p : 1.0;  // `one` shades the chosen hit only, divided by p
      out.dir[c] += e2 * a * a * f * hs.sD[c];
      out.pick[c] += e2 * a * a * f * hs.vPick[c];
      out.ind[c] += e2 * a * a / p * hs.sI[c];
      if (!one) {
        // sum_j a_j^2 mu_j^2 / p_j - (sum_j a_j mu_j)^2 over the continuation means mu_j = E I_j,
        // each square estimated without the bias of its inner noise.
        out.cho[c] += e2 * a * a / p * (hs.mI[c] * hs.mI[c] - hs.sI[c] / M);
        cont_sum[c] += a * hs.mI[c];
        cont_noise[c] += a * a * hs.sI[c] / M;
        out.one[c] += e * a * hs.d_first[c] + (int(i) == J ? e * a / p * hs.i_first[c] : 0.0);
      } else {
        out.cho[c] += e2 * a * a / p * (mu * mu - (hs.sD[c] + hs.sI[c]) / M);
        cont_sum[c] += a * mu;
        cont_noise[c] += a * a * (hs.sD[c] + hs.sI[c]) / M;
        if (int(i) == J) out.one[c] += e * a / p * (hs.d_first[c] + hs.i_first[c]);
      }
    }
    if (int(i) == J) {
      out.continued = true;
      out.cont_weight = hits[i].a * float(1 / p);
    }
  }
  for (int c = 0; c < 3; ++c) out.cho[c] -= e2 * (cont_sum[c] * cont_sum[c] - cont_noise[c]);
  return out;
}

/// Between-group variance of the outer samples' G grouped by `group`, less the share their
/// within-group noise adds to the group means (one-way ANOVA): sum_g pi_g (m_g - m_parent(g))^2.
double between_groups(const std::vector<Outer>& outs, int c, int (*group)(const Outer&), int (*parent)(const Outer&)) {
  struct Acc {
    double n = 0, sum = 0, sum2 = 0;
  };
  std::vector<Acc> g(16), pg(16);
  for (const Outer& o : outs) {
    Acc& a = g[size_t(group(o))];
    a.n += 1;
    a.sum += o.G[c];
    a.sum2 += o.G[c] * o.G[c];
    Acc& b = pg[size_t(parent(o))];
    b.n += 1;
    b.sum += o.G[c];
  }
  double K = double(outs.size()), between = 0, within = 0;
  int ng = 0, npg = 0;
  for (const Acc& b : pg) npg += b.n > 0;
  for (const Outer& o : outs) {
    const Acc& a = g[size_t(group(o))];
    const Acc& b = pg[size_t(parent(o))];
    double d = a.sum / a.n - b.sum / b.n;
    between += d * d / K;
  }
  for (const Acc& a : g) {
    if (a.n < 1) continue;
    ++ng;
    double m = a.sum / a.n;
    within += (a.sum2 - a.n * m * m) / K;
  }
  return std::max(0.0, between - within * double(ng - npg) / K);
}

int group_none(const Outer&) { return 0; }
int group_channel(const Outer& o) { return o.channel; }
int group_channel_axis(const Outer& o) { return o.channel * 3 + o.axis; }

PixelResult measure_pixel(const Scenes& sc, const Options& o, int px, int py) {
  const RenderScene& s = *sc.s;
  PixelResult res;
  Ray cam;
  CameraHit x;
  if (!shading_point(s, px, py, cam, x)) return res;
  res.valid = true;
  const uint64_t key = hash_values(o.seed, uint32_t(px), uint32_t(py));
  integrator_samples(s, o, key, px, py, cam, res);

  Pcg32 rng(key, 0x853c49e6748fea9bULL);
  std::vector<Outer> outs;
  outs.reserve(size_t(o.outer));
  for (int k = 0; k < o.outer; ++k) outs.push_back(outer_sample(sc, x, o, key, px, py, k, rng));
  const double K = double(outs.size());
  D3 probe_mean{}, cont_mean{};
  double nc = 0;
  for (const Outer& u : outs) {
    res.hits_per_probe += double(u.hits) / K;
    res.empty_probes += (u.hits == 0) / K;
    for (int c = 0; c < 3; ++c) probe_mean[c] += u.probe_weight[c] / K;
    if (u.continued) {
      nc += 1;
      for (int c = 0; c < 3; ++c) cont_mean[c] += u.cont_weight[c];
    }
  }
  for (int c = 0; c < 3; ++c) {
    Moments G, one;
    double noise = 0, dir = 0, pick = 0, ind = 0, cho = 0;
    for (const Outer& u : outs) {
      G.add(u.G[c]);
      one.add(u.one[c]);
      noise += u.noise[c] / K;
      dir += u.dir[c] / K;
      pick += u.pick[c] / K;
      ind += u.ind[c] / K;
      cho += u.cho[c] / K;
    }
    res.model_mean[c] = G.mean;
    res.model_mean_se[c] = std::sqrt(G.var() / K);
    res.one_var[c] = one.var();
    res.one_var_se[c] = one.var_se();
    res.v_probe[c] = G.var() - noise;
    res.v_channel[c] = between_groups(outs, c, group_channel, group_none);
    res.v_axis[c] = between_groups(outs, c, group_channel_axis, group_channel);
    res.v_direct_pick[c] = pick;
    res.v_direct[c] = dir;
    res.v_indirect[c] = ind;
    res.v_choice[c] = cho;
    for (const Outer& u : outs) {
      if (probe_mean[c] > 0) res.probe_w[c].push_back(float(u.probe_weight[c] / probe_mean[c]));
      if (u.continued && cont_mean[c] > 0) res.cont_w[c].push_back(float(u.cont_weight[c] * nc / cont_mean[c]));
    }
  }
  return res;
}

/// Percentile q in [0, 1] of v (sorted in place).
double percentile(std::vector<float>& v, double q) {
  if (v.empty()) return 0;
  size_t i = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + long(i), v.end());
  return v[i];
}

void print_distribution(const char* label, std::array<std::vector<float>, 3>& w) {
  std::printf("  %-34s", label);
  for (int c = 0; c < 3; ++c) {
    std::vector<float>& v = w[size_t(c)];
    if (v.empty()) {
      std::printf(" | %c -", "RGB"[c]);
      continue;
    }
    // Share of the variance (about the mean 1) carried by the samples above the 99.9th percentile.
    double p999 = percentile(v, 0.999), tot = 0, top = 0;
    for (float x : v) {
      double d = (double(x) - 1) * (double(x) - 1);
      tot += d;
      if (x > p999) top += d;
    }
    double mx = *std::max_element(v.begin(), v.end());
    std::printf(" | %c p50 %5.2f p99 %6.2f p99.9 %7.2f max %8.1f top0.1%% %4.1f%%", "RGB"[c], percentile(v, 0.5),
                percentile(v, 0.99), p999, mx, tot > 0 ? 100 * top / tot : 0.0);
  }
  std::printf("\n");
}

/// The integrator's variance of the n-sample mean at a fixed shading point, times n, over
/// independent scramblings (replicates): flat in n for plain Monte Carlo, falling where the
/// low-discrepancy sampler stratifies the estimate. Returns per n the sum over the points.
std::vector<D3> convergence(const RenderScene& s, const Options& o, const std::vector<std::pair<int, int>>& pix,
                            const std::vector<int>& ns, int replicates) {
  std::vector<std::vector<D3>> per(pix.size(), std::vector<D3>(ns.size()));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pix.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      auto [px, py] = pix[p];
      Ray cam;
      CameraHit x;
      if (!shading_point(s, px, py, cam, x)) continue;
      for (size_t k = 0; k < ns.size(); ++k) {
        std::array<Moments, 3> m;
        for (int rep = 0; rep < replicates; ++rep) {
          PixelKeys keys(hash_values(o.seed, uint32_t(px), uint32_t(py), uint32_t(rep), 0xc0417u), px, py);
          Rgb sum;
          for (int i = 0; i < ns[k]; ++i) {
            Sampler sm(keys, uint32_t(i));
            PathResult pr = trace_path(s, cam, sm);
            if (pr.L.is_finite()) sum += pr.L;
          }
          for (int c = 0; c < 3; ++c) m[c].add(sum[c] / float(ns[k]));
        }
        for (int c = 0; c < 3; ++c) per[p][k][c] = m[c].var() * ns[k];
      }
    }
  });
  std::vector<D3> out(ns.size());
  for (const auto& v : per)
    for (size_t k = 0; k < ns.size(); ++k)
      for (int c = 0; c < 3; ++c) out[k][c] += v[k][c];
  return out;
}

int run(const Options& o) {
  Shot shot = load_shot(o.shot);
  auto loader = [](const std::string& p) { return read_image(p); };
  int frame = o.frame > std::numeric_limits<int>::min() ? o.frame : shot.render.frame_start;
  auto scene = build_render_scene(shot, frame, loader);
  // After the first bounce the integrator shades subsurface materials as Lambertian (the shots
  // measured here use diffuse_depth 1): the continuation is traced in a copy that does so, one
  // bounce shorter.
  Shot lamb = shot;
  for (MaterialDesc& m : lamb.materials) {
    if (m.type != MaterialType::Subsurface) continue;
    if (m.subsurface.diffuse_depth != 1)
      throw std::runtime_error(o.shot + ": material '" + m.name + "': diffuse_depth is " +
                               std::to_string(m.subsurface.diffuse_depth) +
                               "; the decomposition models diffuse_depth 1 (Lambertian after the first bounce)");
    if (m.subsurface.coat)
      throw std::runtime_error(o.shot + ": material '" + m.name + "': has a coat; the decomposition models " +
                               "the subsurface branch only");
    m.type = MaterialType::Diffuse;
  }
  auto lamb_scene = build_render_scene(lamb, frame, loader);
  lamb_scene->settings.max_depth = scene->settings.max_depth - 1;
  lamb_scene->settings.rr_depth = std::max(0, scene->settings.rr_depth - 1);
  Scenes sc{scene.get(), lamb_scene.get()};

  // Shading points: pixel centres hitting a subsurface object, evenly spread over them.
  std::vector<std::pair<int, int>> cand;
  for (int y = 0; y < scene->settings.height; ++y)
    for (int x = 0; x < scene->settings.width; ++x) {
      Ray r;
      CameraHit sp;
      if (shading_point(*scene, x, y, r, sp)) cand.emplace_back(x, y);
    }
  if (cand.empty()) throw std::runtime_error(o.shot + ": no pixel centre sees a subsurface object");
  std::vector<std::pair<int, int>> pix;
  int n = std::min<int>(o.pixels, int(cand.size()));
  for (int i = 0; i < n; ++i) pix.push_back(cand[size_t((2 * i + 1) * cand.size() / (2 * size_t(n)))]);

  CameraHit first;
  {
    Ray r;
    shading_point(*scene, pix[0].first, pix[0].second, r, first);
  }
  const RgbProfile& prof = first.profile;
  const ProbeOptions& opt = first.options;
  std::printf("subsurface variance decomposition: %s, frame %d\n", o.shot.c_str(), frame);
  std::printf(
      "  %zu of %zu subsurface pixels; %d probes x %d exit samples each (direct and continuation); "
      "integrator check %d samples per point\n",
      pix.size(), cand.size(), o.outer, o.inner, o.real);
  std::printf("  profile Rmax %.4f; channel d or rmax:", prof.rmax());
  for (int c = 0; c < 3; ++c)
    if (prof.active(c)) std::printf(" %c %.5f", "RGB"[c], prof.channels[size_t(c)].lobes[0].lobe.parameter());
  std::printf("; %zu lights; probe axes %s (p_n %.3g%s), hits %s\n", scene->lights.size(),
              opt.axes == ProbeAxes::mis     ? "mis"
              : opt.axes == ProbeAxes::split ? "split"
                                             : "normal",
              axis_probability(2, opt), opt.adaptive_normal_probability ? " at the first point: auto" : "",
              opt.hits == ProbeHits::all ? "all" : "one");

  std::vector<PixelResult> results(pix.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pix.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) results[i] = measure_pixel(sc, o, pix[i].first, pix[i].second);
  });

  // Sums over the shading points, per channel (variances add up as the RMSE over pixels does).
  struct Sum {
    D3 v{}, se2{};
  };
  auto total = [&](auto get, auto get_se) {
    Sum s;
    for (const PixelResult& r : results)
      if (r.valid)
        for (int c = 0; c < 3; ++c) {
          s.v[c] += get(r)[c];
          s.se2[c] += get_se(r)[c] * get_se(r)[c];
        }
    return s;
  };
  auto zero = [](const PixelResult&) { return D3{}; };
  Sum real_mean = total([](const PixelResult& r) { return r.real_mean; },
                        [&](const PixelResult& r) {
                          D3 se;
                          for (int c = 0; c < 3; ++c) se[c] = std::sqrt(r.real_var[c] / o.real);
                          return se;
                        });
  Sum model_mean =
      total([](const PixelResult& r) { return r.model_mean; }, [](const PixelResult& r) { return r.model_mean_se; });
  Sum real_var =
      total([](const PixelResult& r) { return r.real_var; }, [](const PixelResult& r) { return r.real_var_se; });
  Sum one_var =
      total([](const PixelResult& r) { return r.one_var; }, [](const PixelResult& r) { return r.one_var_se; });
  Sum jit = total([](const PixelResult& r) { return r.jitter_var; }, zero);
  Sum channel = total([](const PixelResult& r) { return r.v_channel; }, zero);
  Sum axis = total([](const PixelResult& r) { return r.v_axis; }, zero);
  Sum probe = total([](const PixelResult& r) { return r.v_probe; }, zero);
  Sum pick = total([](const PixelResult& r) { return r.v_direct_pick; }, zero);
  Sum dir = total([](const PixelResult& r) { return r.v_direct; }, zero);
  Sum ind = total([](const PixelResult& r) { return r.v_indirect; }, zero);
  Sum cho = total([](const PixelResult& r) { return r.v_choice; }, zero);
  D3 model{};
  for (int c = 0; c < 3; ++c) model[c] = probe.v[c] + dir.v[c] + ind.v[c] + cho.v[c];
  const double np = double(pix.size());

  auto row = [&](const char* label, const D3& v) {
    std::printf("  %-44s", label);
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
      std::printf(" %11.4g", v[c] / np);
      sum += v[c];
    }
    std::printf(" %11.4g\n", sum / 3 / np);
  };
  auto ratio_row = [&](const char* label, const Sum& a, const Sum& b) {
    std::printf("  %-44s", label);
    double sa = 0, sb = 0, sea = 0, seb = 0;
    for (int c = 0; c < 3; ++c) {
      double r = a.v[c] / b.v[c];
      double se = r * std::sqrt(a.se2[c] / (a.v[c] * a.v[c]) + b.se2[c] / (b.v[c] * b.v[c]));
      std::printf("  %5.3f+-%.3f", r, se);
      sa += a.v[c];
      sb += b.v[c];
      sea += a.se2[c];
      seb += b.se2[c];
    }
    double r = sa / sb;
    std::printf("  %5.3f+-%.3f\n", r, r * std::sqrt(sea / (sa * sa) + seb / (sb * sb)));
  };
  std::printf("\n  per shading point, averaged                          R           G           B      mean RGB\n");
  row("integrator mean (fixed camera ray)", real_mean.v);
  row("integrator per-sample variance (fixed ray)", real_var.v);
  row("  with the pixel's jitter (as rendered)", jit.v);
  row("model mean", model_mean.v);
  row("model variance, assembled from the terms", model);
  row("model variance, one-sample estimates", one_var.v);
  ratio_row("check: model / integrator mean", model_mean, real_mean);
  ratio_row("check: model one-sample / integrator variance", one_var, real_var);
  Sum model_sum;
  model_sum.v = model;
  model_sum.se2 = one_var.se2;
  ratio_row("check: model assembled / integrator variance", model_sum, real_var);

  std::printf("\n  share of the per-sample variance (model)             R           G           B      all\n");
  auto share = [&](const char* label, const D3& v) {
    std::printf("  %-44s", label);
    double s = 0, t = 0;
    for (int c = 0; c < 3; ++c) {
      std::printf(" %10.1f%%", 100 * v[c] / model[c]);
      s += v[c];
      t += model[c];
    }
    std::printf(" %9.1f%%\n", 100 * s / t);
  };
  D3 rest{}, dir_rest{};
  for (int c = 0; c < 3; ++c) {
    rest[c] = probe.v[c] - channel.v[c] - axis.v[c];
    dir_rest[c] = dir.v[c] - pick.v[c];
  }
  share("probe: channel choice", channel.v);
  share("probe: axis choice", axis.v);
  share("probe: radius, angle, hits (hit weights)", rest);
  share("exit direct: light choice", pick.v);
  share("exit direct: light sample, visibility, MIS", dir_rest);
  share("exit indirect (continuation path)", ind.v);
  share("choice of the continued hit", cho.v);
  // Not a term of the decomposition: the fixed ray's point against the pixel's (and the
  // shutter's) spread of points, which also differ in their own variance.
  std::printf("  %-44s", "(as rendered, jittered / fixed-ray variance)");
  for (int c = 0; c < 3; ++c) std::printf(" %11.3f", jit.v[c] / real_var.v[c]);
  std::printf("\n");

  double hpp = 0, empty = 0;
  std::array<std::vector<float>, 3> rw, pw, cw;
  for (PixelResult& r : results) {
    if (!r.valid) continue;
    hpp += r.hits_per_probe / np;
    empty += r.empty_probes / np;
    for (int c = 0; c < 3; ++c) {
      rw[c].insert(rw[c].end(), r.real_w[c].begin(), r.real_w[c].end());
      pw[c].insert(pw[c].end(), r.probe_w[c].begin(), r.probe_w[c].end());
      cw[c].insert(cw[c].end(), r.cont_w[c].begin(), r.cont_w[c].end());
    }
  }
  std::printf("\n  probes: %.2f hits each, %.1f%% find none\n", hpp, 100 * empty);
  std::printf(
      "  weights divided by their mean at each shading point (share of variance above the 99.9th percentile)\n");
  print_distribution("sample value F (integrator)", rw);
  print_distribution("probe weight sum_i a_i", pw);
  print_distribution("continuation weight a_J / p_J", cw);

  if (o.convergence) {
    // A subset of the points: sum over n of n x replicates paths each.
    std::vector<std::pair<int, int>> sub;
    for (size_t i = 0; i < pix.size(); i += std::max<size_t>(1, pix.size() / 32)) sub.push_back(pix[i]);
    const std::vector<int> ns{1, 4, 16, 64, 256};
    const int reps = 48;
    std::vector<D3> cv = convergence(*scene, o, sub, ns, reps);
    std::printf(
        "\n  integrator: n x variance of the n-sample mean at a fixed point, relative to n = 1 (%zu points, %d "
        "scramblings each; 1 = plain Monte Carlo)\n",
        sub.size(), reps);
    for (size_t k = 0; k < ns.size(); ++k) {
      std::printf("  n = %-4d", ns[k]);
      double a = 0, b = 0;
      for (int c = 0; c < 3; ++c) {
        std::printf("  %c %6.3f", "RGB"[c], cv[k][c] / cv[0][c]);
        a += cv[k][c];
        b += cv[0][c];
      }
      std::printf("  all %6.3f\n", a / b);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.frame = std::numeric_limits<int>::min();
  try {
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      auto num = [&](const char* opt) {
        if (i + 1 >= argc) throw std::runtime_error(std::string("option ") + opt + ": missing value");
        char* end = nullptr;
        long v = std::strtol(argv[++i], &end, 10);
        if (!end || *end || v < 1)
          throw std::runtime_error(std::string("option ") + opt + ": expected an integer >= 1");
        return int(v);
      };
      if (a == "--pixels")
        o.pixels = num("--pixels");
      else if (a == "--outer")
        o.outer = num("--outer");
      else if (a == "--inner")
        o.inner = std::max(2, num("--inner"));
      else if (a == "--real")
        o.real = std::max(2, num("--real"));
      else if (a == "--threads")
        o.threads = num("--threads");
      else if (a == "--seed")
        o.seed = uint64_t(num("--seed"));
      else if (a == "--frame")
        o.frame = num("--frame");
      else if (a == "--convergence")
        o.convergence = true;
      else if (a == "--quick") {
        o.pixels = 32;
        o.outer = 192;
        o.inner = 16;
        o.real = 1024;
      } else if (a.rfind("--", 0) == 0 || !o.shot.empty())
        throw std::runtime_error("unknown option or extra argument " + a);
      else
        o.shot = a;
    }
    if (o.shot.empty())
      throw std::runtime_error(
          "usage: bench_sss_variance SHOT.json [--pixels N] [--outer K] [--inner M] [--real N] [--threads N] "
          "[--seed S] [--frame F] [--quick] [--convergence]");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sss_variance: %s\n", e.what());
    return 2;
  }
  try {
    std::unique_ptr<tbb::global_control> gc;
    if (o.threads > 0)
      gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
    return run(o);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sss_variance: %s\n", e.what());
    return 1;
  }
}
