// The claims of King et al. 2013 as measured ratios, in the renderer:
//  1. probe axes: `normal` vs `mis` on a flat slab and on a sphere about Rmax in radius
//     (variance per pixel at equal spp, and efficiency = 1 / (variance x time));
//  2. lobes: `widest` vs `mis` on a three-lobe profile;
//  3. hits: `one` vs `all` at equal time on a slab thinner than Rmax;
//  4. probe rays (all hits collected, ROBUST probe scene) per second against a bare Embree
//     rtcIntersect1 loop over the same segments.
// Variance per pixel comes from two renders with different seeds: E[(a - b)^2] / 2.
//
//   bench_bssrdf [--spp N] [--threads N]
#include <embree3/rtcore.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "shading/bssrdf/probe.h"
#include "src/core/sampler.h"
#include "src/render/renderer.h"

using namespace dermis;
using Clock = std::chrono::steady_clock;

namespace {

int g_spp = 16, g_threads = 0;

TriangleMesh box(Vec3 lo, Vec3 hi) {
  TriangleMesh m;
  m.name = "box";
  m.positions = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                 {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
               2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
  return m;
}

TriangleMesh uv_sphere(float radius, int nu, int nv) {
  TriangleMesh m;
  m.name = "sphere";
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      float th = kPi * float(j) / float(nv), ph = 2 * kPi * float(i) / float(nu);
      m.positions.push_back(Vec3{std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph)} * radius);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t a = uint32_t(j * (nu + 1) + i), b = a + 1, c = a + uint32_t(nu) + 2, d = a + uint32_t(nu) + 1;
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  return m;
}

struct Setup {
  MaterialDesc material;
  TriangleMesh mesh;
  Vec3 eye;
};

std::unique_ptr<RenderScene> make_scene(const Setup& su, uint64_t seed, int spp) {
  auto s = std::make_unique<RenderScene>();
  s->settings.width = 48;
  s->settings.height = 48;
  s->settings.spp = spp;
  s->settings.max_depth = 3;
  s->settings.seed = seed;
  CameraDesc cam;
  cam.fov_degrees = 12;
  cam.camera_to_world = Transform::look_at(
      su.eye, {0, 0, 0}, std::abs(su.eye.x) + std::abs(su.eye.z) > 0 ? Vec3{0, 1, 0} : Vec3{0, 0, -1});
  s->camera = std::make_unique<Camera>(cam, 48, 48);
  s->materials = {make_material(su.material, 0)};
  s->set_object_material(s->accel.add(su.mesh), 0);
  s->accel.set_probe_set(0, 0);
  s->accel.commit();
  LightDesc key;
  key.type = LightType::Distant;
  key.direction = normalize(Vec3{-0.3f, -1, -0.5f});
  key.angle_degrees = 5;
  key.intensity = 3;
  s->lights.emplace_back(key, nullptr);
  LightDesc env;
  env.type = LightType::Environment;
  env.intensity = 0.3f;
  s->lights.emplace_back(env, nullptr);
  s->infinite_lights = {0, 1};
  s->commit_lights();
  return s;
}

struct Noise {
  double variance = 0;  ///< mean per-pixel variance of the green channel over covered pixels
  double seconds = 0;   ///< one render
};

Noise measure(const Setup& su, int spp) {
  FrameOptions fo;
  fo.threads = g_threads;
  FrameStats a_st, b_st;
  Image a = render_frame(*make_scene(su, 11, spp), fo, &a_st);
  Image b = render_frame(*make_scene(su, 12, spp), fo, &b_st);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (a.pixel(x, y)[3] < 1 || b.pixel(x, y)[3] < 1) continue;
      double d = double(a.pixel(x, y)[1]) - double(b.pixel(x, y)[1]);
      sum += d * d / 2;
      ++n;
    }
  return {n ? sum / n : 0, (a_st.seconds + b_st.seconds) / 2};
}

MaterialDesc base_material() {
  MaterialDesc m;
  m.type = MaterialType::Subsurface;
  m.albedo = Rgb(0.8f, 0.6f, 0.5f);
  m.subsurface.set_single(LobeKind::burley, Rgb(0.4f, 0.25f, 0.15f));
  m.subsurface.boundary = BoundaryKind::lambert;
  return m;
}

void compare(const char* what, const Setup& a, const char* an, const Setup& b, const char* bn) {
  Noise na = measure(a, g_spp), nb = measure(b, g_spp);
  std::printf("%-34s %-8s var %.3e (%.3f s)  %-8s var %.3e (%.3f s)  variance %s/%s = %.3f  efficiency %s/%s = %.3f\n",
              what, an, na.variance, na.seconds, bn, nb.variance, nb.seconds, an, bn, na.variance / nb.variance, an, bn,
              (nb.variance * nb.seconds) / (na.variance * na.seconds));
}

void probe_rate() {
  // Probes around points of a sphere: all hits through the probe scene vs closest hit
  // through a bare Embree scene of the same triangles.
  TriangleMesh sphere = uv_sphere(1, 256, 128);
  Accel accel;
  accel.add(sphere);
  accel.set_probe_set(0, 0);
  accel.commit();
  MaterialDesc m = base_material();
  RgbProfile prof = make_material(m).profile_at({}, m.albedo.value);
  std::vector<Ray> rays;
  Pcg32 rng(5);
  for (int i = 0; i < 400000; ++i) {
    Vec3 n = square_to_uniform_sphere({rng.uniform(), rng.uniform()});
    Frame f = Frame::from_normal(n);
    auto seg = sample_probe(n, f, prof, rng.uniform(), rng.uniform());
    if (!seg) continue;
    Vec3 d = seg->end - seg->start;
    float len = length(d);
    rays.push_back(Ray{seg->start, d / len, 0, len, 0.5f});
  }
  std::vector<Hit> hits;
  size_t total = 0;
  auto t0 = Clock::now();
  for (const Ray& r : rays) {
    accel.probe(0, r, hits);
    total += hits.size();
  }
  double probe_s = std::chrono::duration<double>(Clock::now() - t0).count();
  RTCDevice dev = rtcNewDevice(nullptr);
  RTCScene sc = rtcNewScene(dev);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, sphere.positions.size()),
              sphere.positions.data(), sphere.positions.size() * 12);
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, sphere.triangle_count()),
              sphere.indices.data(), sphere.indices.size() * 4);
  rtcCommitGeometry(g);
  rtcAttachGeometry(sc, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(sc);
  size_t found = 0;
  t0 = Clock::now();
  for (const Ray& r : rays) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray = {r.o.x, r.o.y, r.o.z, r.tmin, r.d.x, r.d.y, r.d.z, r.time, r.tmax, 0xffffffffu, 0, 0};
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(sc, &ctx, &rh);
    found += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }
  double bare_s = std::chrono::duration<double>(Clock::now() - t0).count();
  rtcReleaseScene(sc);
  rtcReleaseDevice(dev);
  std::printf("probe rays (all hits, ROBUST)     %zu in %.3f s = %.2f M/s, %.2f hits each\n", rays.size(), probe_s,
              double(rays.size()) / probe_s * 1e-6, double(total) / double(rays.size()));
  std::printf("bare Embree closest hit, same rays %zu in %.3f s = %.2f M/s (%zu hit)\n", rays.size(), bare_s,
              double(rays.size()) / bare_s * 1e-6, found);
  std::printf("ratio probes / bare Embree rays = %.3f (one thread each)\n", bare_s / probe_s);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--spp" && i + 1 < argc)
      g_spp = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      g_threads = std::atoi(argv[++i]);
  }
  std::printf("subsurface sampling strategies, 48x48 crops, %d spp, two seeds per measurement\n", g_spp);
  MaterialDesc mis = base_material(), normal = base_material();
  normal.subsurface.options.axes = ProbeAxes::normal;
  Setup flat_mis{mis, box({-8, -6, -8}, {8, 0, 8}), {0, 10, 0.001f}}, flat_n = flat_mis;
  flat_n.material = normal;
  compare("axes, flat slab", flat_n, "normal", flat_mis, "mis");
  MaterialDesc split = base_material();
  split.subsurface.options.axes = ProbeAxes::split;
  Setup flat_split = flat_mis;
  flat_split.material = split;
  compare("axes, flat slab (split)", flat_split, "split", flat_mis, "mis");
  // A sphere of radius ~Rmax of the red channel seen from the side: curved and perpendicular.
  float rmax = make_material(mis).profile_at({}, mis.albedo.value).rmax();
  std::printf("(profile Rmax = %.3f)\n", rmax);
  Setup ball_mis{mis, uv_sphere(rmax, 128, 64), {0, 0, rmax * 10}}, ball_n = ball_mis;
  ball_n.material = normal;
  compare("axes, sphere of radius Rmax", ball_n, "normal", ball_mis, "mis");
  // A sphere of radius one red mean free path: curved everywhere at the profile's scale.
  float mfp = mis.subsurface.lobes[0].radius.r;
  Setup small_mis{mis, uv_sphere(mfp, 128, 64), {0, 0, mfp * 10}}, small_n = small_mis;
  small_n.material = normal;
  compare("axes, sphere of radius 1 mfp", small_n, "normal", small_mis, "mis");
  Setup small_split = small_mis;
  small_split.material = split;
  compare("axes, sphere of radius 1 mfp (split)", small_split, "split", small_mis, "mis");
  MaterialDesc lobes = base_material();
  lobes.subsurface.lobes = {{LobeKind::gaussian, Rgb(0.5f), Rgb(0.02f)},
                            {LobeKind::gaussian, Rgb(0.3f), Rgb(0.1f)},
                            {LobeKind::gaussian, Rgb(0.2f), Rgb(0.4f)}};
  MaterialDesc widest = lobes;
  widest.subsurface.options.lobes = LobeSampling::widest;
  Setup l_mis{lobes, box({-8, -6, -8}, {8, 0, 8}), {0, 10, 0.001f}}, l_w = l_mis;
  l_w.material = widest;
  compare("lobes, 3-lobe profile, flat slab", l_w, "widest", l_mis, "mis");
  MaterialDesc one = base_material();
  one.subsurface.options.hits = ProbeHits::one;
  float thin = 0.3f * rmax;
  Setup t_all{mis, box({-8, -thin, -8}, {8, 0, 8}), {0, 10, 0.001f}}, t_one = t_all;
  t_one.material = one;
  compare("hits, slab 0.3 Rmax thick", t_one, "one", t_all, "all");
  probe_rate();
  return 0;
}
