// The area-sampling reference estimator of the subsurface integral (the estimator and its
// density: shading/bssrdf/reference.h), producing the same probe-hit list as the disk probes
// of King, Kulla, Conty and Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013.
#include "src/render/subsurface_reference.h"

#include <algorithm>
#include <cmath>

#include "src/render/hit_point.h"
#include "src/render/render_scene.h"

namespace dermis {

void sample_reference_hits(const ProbeContext& c, BounceSampler& bs, std::vector<ProbeHit>& hits) {
  hits.clear();
  const SubsurfaceParams& params = c.m.subsurface;
  const float rmax = c.profile.rmax();
  if (!(rmax > 0)) return;
  static thread_local std::vector<SetTriangle> tris;
  static thread_local std::vector<double> cdf;
  static thread_local std::vector<double> weight;
  c.s.accel.set_triangles_near(params.set, c.xo.p, rmax, c.xo.time, tris);

  // Cumulative a_i g_i over the candidate triangles, in double: there may be thousands.
  cdf.resize(tris.size());
  weight.resize(tris.size());
  double total = 0;
  const ReferenceTriangleWeight g(c.profile);
  for (size_t i = 0; i < tris.size(); ++i) {
    const SetTriangle& t = tris[i];
    double area = 0.5 * double(length(cross(t.p[1] - t.p[0], t.p[2] - t.p[0])));
    weight[i] = params.test.reference_area_only ? 1.0 : double(g(t.distance));
    total += area * weight[i];
    cdf[i] = total;
  }
  if (!(total > 0) || !std::isfinite(total)) return;

  const int n = std::max(params.reference_samples, 1);
  const Ray at_time{c.xo.p, {0, 0, 1}, 0, 0, c.xo.time};  // make_probe_point reads its time only
  for (int k = 0; k < n; ++k) {
    Vec2 u = k == 0 ? bs.get(BounceDim::probe) : bs.extra(BounceDim::probe, uint32_t(k));
    // Triangle j with probability a_j g_j / total; what is left of u.x inside its interval
    // is the first warp number (the reuse of one number, as sample_probe does).
    double x = double(u.x) * total;
    size_t j = size_t(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
    j = std::min(j, tris.size() - 1);
    double lo = j == 0 ? 0.0 : cdf[j - 1];
    double width = cdf[j] - lo;
    if (!(width > 0)) continue;
    float s1 = float(std::clamp((x - lo) / width, 0.0, double(kOneMinusEpsilon)));
    // A uniform point on the triangle: barycentrics (1 - sqrt s1, sqrt s1 (1 - s2), sqrt s1 s2).
    float root = std::sqrt(s1);
    Hit h;
    h.u = root * (1 - u.y);
    h.v = root * u.y;
    h.mesh = tris[j].object;
    h.prim = tris[j].prim;
    // The exit faces out on the side the path entered from, as for probe hits.
    ShadingPoint sp = make_probe_point(c.s, h, at_time, c.xo.side, c.cone_width);
    float r = length(sp.p - c.xo.p);
    if (!(r <= rmax)) continue;  // outside the sphere the probes cover: the integrand is 0
    const Material& mi = c.s.material(sp.object);
    // why: probe scenes hold only subsurface objects of the set; anything else is a bug.
    if (!mi.is_subsurface()) continue;
    Rgb a_i = mi.albedo_at(sp.texture());
    // 1 / (N p(xi)) = total / (N g_j).
    float inv_pdf = float(total / (weight[j] * double(n)));
    Rgb w = c.m.blended_albedo(c.albedo, a_i) * c.profile.shape(r) * inv_pdf;
    if (w.is_black() || !w.is_finite()) continue;
    hits.push_back({sp, &mi, w});
  }
}

float radial_disk_factor(Vec3 xo, Vec3 xi, const ProbeSegment& seg) {
  if (!(seg.radius > 0)) return 0;
  float f = length(xi - xo) / seg.radius;
  return std::isfinite(f) ? f : 0.0f;
}

}  // namespace dermis
