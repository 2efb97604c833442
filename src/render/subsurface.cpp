#include "src/render/subsurface.h"

#include <cmath>
#include <vector>

#include "shading/bsdf/fresnel.h"
#include "src/core/sampling.h"
#include "src/render/direct_light.h"
#include "src/render/render_scene.h"

namespace dermis {

SubsurfaceMaterial SubsurfaceMaterial::from_desc(const MaterialDesc& d, uint32_t set) {
  const SubsurfaceDesc& s = d.subsurface;
  SubsurfaceMaterial m;
  m.albedo = d.albedo;
  m.ior = d.ior;
  m.set = set;
  m.diffuse_depth = s.diffuse_depth;
  switch (s.profile) {
    case SubsurfaceDesc::Profile::Burley:
      m.profile = make_burley_profile(d.albedo, s.radius, s.scale);
      break;
    case SubsurfaceDesc::Profile::Cubic:
      m.profile = make_cubic_profile(d.albedo, s.radius, s.scale);
      break;
    case SubsurfaceDesc::Profile::Gaussian:
      m.profile = make_gaussian_profile(d.albedo, s.radius, s.scale);
      break;
    case SubsurfaceDesc::Profile::Lobes: {
      std::vector<LobeSpec> lobes;
      for (const auto& l : s.lobes) {
        LobeKind k = l.kind == ProfileLobeDesc::Kind::Cubic      ? LobeKind::cubic
                     : l.kind == ProfileLobeDesc::Kind::Gaussian ? LobeKind::gaussian
                                                                 : LobeKind::burley;
        lobes.push_back({k, l.weight, l.radius});
      }
      m.profile = make_mixture_profile(d.albedo, lobes, s.scale);
      break;
    }
  }
  m.options.axes = s.axes_split ? ProbeAxes::split : s.axes_mis ? ProbeAxes::mis : ProbeAxes::normal;
  m.options.lobes = s.lobes_mis ? LobeSampling::mis : LobeSampling::widest;
  m.options.heuristic = s.power_heuristic ? MisHeuristic::power : MisHeuristic::balance;
  m.options.hits = s.all_hits ? ProbeHits::all : ProbeHits::one;
  m.boundary = s.boundary == SubsurfaceDesc::Boundary::Lambert ? SubsurfaceBoundary::lambert()
                                                               : SubsurfaceBoundary::fresnel(d.ior);
  if (s.coat) m.coat = GgxDistribution(GgxDistribution::roughness_to_alpha(s.coat_roughness));
  return m;
}

namespace {

/// Up to this many lights, every exit hit samples each light once instead of choosing one.
constexpr int kExitAllLights = 4;

/// The exit lobe B(cos theta_i) / pi, sampled by cosine.
struct ExitLobe {
  const SubsurfaceBoundary& b;
  Rgb eval(Vec3, Vec3 wi) const { return Rgb(wi.z > 0 ? b.eval(wi.z) * kInvPi : 0.0f); }
  float pdf(Vec3, Vec3 wi) const { return cosine_hemisphere_pdf(wi.z); }
};

/// The coat's specular reflection: F(wo.h) D G2 / (4 cos_o cos_i), by visible normals.
struct CoatLobe {
  const GgxDistribution& ggx;
  float ior;
  Rgb eval(Vec3 wo, Vec3 wi) const {
    if (wo.z <= 0 || wi.z <= 0) return {};
    Vec3 h = half_vector(wo, wi);
    if (length_squared(h) == 0) return {};
    return Rgb(fresnel_dielectric(dot(wo, h), ior) * ggx.D(h) * ggx.G2(wo, wi) / (4 * wo.z * wi.z));
  }
  float pdf(Vec3 wo, Vec3 wi) const { return ggx.reflection_pdf(wo, wi); }
};

/// One probe hit with its surface data and weight R(r) / pdf.
struct ProbeHit {
  SurfacePoint sp;
  Rgb weight;
};

/// Probability of taking the coat's specular branch: its reflectance at this angle,
/// kept away from 0 and 1 so that neither branch starves.
float coat_probability(const SubsurfaceMaterial& m, float cos_o) {
  if (!m.coat) return 0;
  return std::clamp(fresnel_dielectric(cos_o, m.ior), 0.05f, 0.95f);
}

Scatter scatter_coat(const RenderScene& s, const SubsurfaceMaterial& m, const SurfacePoint& xo, const Frame& frame,
                     Vec3 wo_local, float time, float p_coat, Sampler& sampler, uint32_t dim, uint64_t& rays) {
  CoatLobe lobe{*m.coat, m.ior};
  Scatter out;
  sampler.set_dimension(dim + 1);
  Vec2 u_light = sampler.next_2d();
  Vec2 u_dir = sampler.next_2d();
  Vec2 u_pick = sampler.extra_2d(dim, 1);
  out.direct = sample_direct(s, xo, frame, lobe, wo_local, time, u_pick.x, u_light, rays) * (1 / p_coat);
  Vec3 m_local = m.coat->sample_visible(wo_local, u_dir);
  Vec3 wi = reflect(wo_local, m_local);
  float pdf = lobe.pdf(wo_local, wi);
  if (wi.z <= 0 || !(pdf > 0)) return out;
  out.next = true;
  out.p = xo.p;
  out.ng = xo.ng;
  out.wi = frame.to_world(wi);
  out.weight = lobe.eval(wo_local, wi) * (wi.z / (pdf * p_coat));
  out.pdf = pdf * p_coat;
  return out;
}

/// Trace the probe against the set's surfaces at the ray's time; every hit with its weight.
void trace_probe(const RenderScene& s, const SubsurfaceMaterial& m, const SurfacePoint& xo, const Frame& frame,
                 const ProbeSegment& seg, float side, float time, std::vector<ProbeHit>& out, uint64_t& rays) {
  out.clear();
  Vec3 d = seg.end - seg.start;
  float len = length(d);
  if (!(len > 0)) return;
  Ray r{seg.start, d / len, 0, len, time};
  std::vector<Hit> hits;
  s.accel.probe(m.set, r, hits);
  ++rays;
  for (const Hit& h : hits) {
    SurfacePoint sp = s.accel.surface(h, r);
    // The exit faces out on the side the path entered from (in the mesh's orientation).
    if (side < 0) {
      sp.ng = -sp.ng;
      sp.ns = -sp.ns;
    }
    float w = probe_hit_weight(xo.p, frame, m.profile, seg, sp.p, sp.ng, m.options);
    if (!(w > 0)) continue;
    Rgb R = m.profile.eval(length(xo.p - sp.p));
    Rgb weight = R * w;
    if (weight.is_black() || !weight.is_finite()) continue;
    out.push_back({sp, weight});
  }
}

}  // namespace

Scatter scatter_subsurface(const RenderScene& s, const SubsurfaceMaterial& m, const SurfacePoint& xo,
                           const Frame& frame, Vec3 wo_local, float side, float time, Sampler& sampler, uint32_t dim,
                           uint64_t& rays) {
  sampler.set_dimension(dim);
  Vec2 u_branch = sampler.next_2d();  // x: coat or subsurface; y: which hit continues
  float p_coat = coat_probability(m, wo_local.z);
  if (u_branch.x < p_coat) return scatter_coat(s, m, xo, frame, wo_local, time, p_coat, sampler, dim, rays);

  Scatter out;
  out.subsurface = true;
  // Entry: the boundary term at wo, and the branch probability divided out.
  float entry = m.boundary.eval(wo_local.z) / (1 - p_coat);
  sampler.set_dimension(dim + 4);
  Vec2 u_probe = sampler.next_2d();
  static thread_local std::vector<ProbeHit> hits, more;
  if (m.options.axes == ProbeAxes::split) {
    // One probe along each axis; the axes share the sample, shifted (mod 1) by a hashed
    // offset per axis so that each stays stratified across the pixel's samples.
    hits.clear();
    for (int a = 0; a < 3; ++a) {
      Vec2 off = a == 2 ? Vec2{} : sampler.extra_2d(dim + 4, 100 + uint32_t(a));
      float u1 = u_probe.x + off.x, u2 = u_probe.y + off.y;
      u1 -= std::floor(u1);
      u2 -= std::floor(u2);
      auto seg = sample_probe_along(xo.p, frame, m.profile, a, u1, u2, m.options);
      if (!seg) continue;
      trace_probe(s, m, xo, frame, *seg, side, time, more, rays);
      hits.insert(hits.end(), more.begin(), more.end());
    }
  } else {
    auto seg = sample_probe(xo.p, frame, m.profile, u_probe.x, u_probe.y, m.options);
    if (!seg) return out;
    trace_probe(s, m, xo, frame, *seg, side, time, hits, rays);
  }
  if (hits.empty()) return out;

  // One hit by a weighted reservoir (probability divided out), or all of them.
  std::vector<float> lum(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) lum[i] = std::max(hits[i].weight.max_component(), 0.0f);
  size_t first = 0, last = hits.size();
  Rgb one_scale(1);
  if (m.options.hits == ProbeHits::one) {
    auto c = choose_hit(lum, sampler.extra_2d(dim + 4, 0).x);
    if (!c) return out;
    first = size_t(c->index);
    last = first + 1;
    one_scale = Rgb(1 / c->probability);
  }
  // Next-event estimation at every shaded hit through the exit lobe.
  sampler.set_dimension(dim + 1);
  Vec2 u_light0 = sampler.next_2d();
  Vec2 u_exit = sampler.next_2d();
  // The first shaded hit picks its light with a low-discrepancy number too (the free pair of
  // the bounce), so that the light choice is stratified across the pixel's samples.
  sampler.set_dimension(dim + 5);
  float u_pick0 = sampler.next_2d().x;
  ExitLobe exit{m.boundary};
  for (size_t i = first; i < last; ++i) {
    const SurfacePoint& xi = hits[i].sp;
    Frame fi = Frame::from_normal_tangent(xi.ns, xi.dpdu);
    Vec2 u_light = i == first ? u_light0 : sampler.extra_2d(dim + 1, uint32_t(i));
    float u_pick = i == first ? u_pick0 : sampler.extra_2d(dim + 2, uint32_t(i)).x;
    // The exit lobe does not depend on wo; (0,0,1) stands in for it.
    Rgb d;
    const int nl = int(s.lights.size());
    if (nl > 1 && nl <= kExitAllLights) {
      // Few lights: one sample of each (same numbers), so that no light-choice variance is left.
      // sample_direct picks light floor(u_pick n) and divides by its probability 1/n.
      for (int l = 0; l < nl; ++l)
        d += sample_direct(s, xi, fi, exit, {0, 0, 1}, time, (float(l) + 0.5f) / float(nl), u_light, rays);
      d *= 1.0f / float(nl);
    } else {
      d = sample_direct(s, xi, fi, exit, {0, 0, 1}, time, u_pick, u_light, rays);
    }
    out.direct += d * hits[i].weight * one_scale * entry;
  }
  // Continue from one shaded hit chosen in proportion to its weight (no path splitting).
  size_t j = first;
  float pj = 1;
  if (last - first > 1) {
    auto c = choose_hit(std::span<const float>(lum.data() + first, last - first), u_branch.y);
    if (!c) return out;
    j = first + size_t(c->index);
    pj = c->probability;
  }
  const SurfacePoint& xj = hits[j].sp;
  Frame fj = Frame::from_normal_tangent(xj.ns, xj.dpdu);
  Vec3 wi = square_to_cosine_hemisphere(u_exit);
  if (wi.z <= 0) return out;
  out.next = true;
  out.p = xj.p;
  out.ng = dot(xj.ng, xj.ns) >= 0 ? xj.ng : -xj.ng;
  out.wi = fj.to_world(wi);
  if (dot(out.wi, out.ng) <= 0) {
    out.next = false;
    return out;
  }
  // f cos / pdf of the cosine-sampled exit lobe is B(cos theta_i).
  out.weight = hits[j].weight * one_scale * (entry * m.boundary.eval(wi.z) / pj);
  out.pdf = cosine_hemisphere_pdf(wi.z);
  return out;
}

}  // namespace dermis
