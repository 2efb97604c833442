// Light sampling: variance and efficiency of the light samplers and light sampling
// strategies, as ratios measured in one run.
//
//   bench_lights [--res WxH] [--spp N] [--threads N] [--example-res WxH] [--example-spp N]
//                [--no-example] [--images DIR]
//
// 1. examples/08_many_lights (a grid of 100 small quads and spheres of powers spread over
//    two orders of magnitude, at varied heights, over a floor with a few objects) rendered
//    with the uniform, power and BVH light samplers at equal spp.
// 2. examples/04_subsurface rendered with the light sampling of before (uniform choice
//    among all lights, the constant environment included; quads sampled by area) and
//    with each change added in turn: the constant environment left to BSDF sampling,
//    spherical-rectangle sampling of the quad, the light BVH.
// The variance of a configuration is the mean over pixels (and RGB) of (a - b)^2 / 2 for
// two renders with different seeds, leaving out the pixels that see a light directly; efficiency is 1 / (variance *
// seconds). Ratios are against the first configuration of each part.
#include <chrono>
#include <functional>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "src/core/sampler.h"
#include "src/core/version.h"
#include "src/io/color.h"
#include "src/io/image_input.h"
#include "src/render/renderer.h"
#include "src/scene/shot.h"

using namespace dermis;

namespace {

int g_threads = 0;

struct Noise {
  double variance = 0, object_variance = 0;
  double seconds = 0;
  double mean = 0;
};

/// Pixels whose footprint (corners and centre, one pixel around) sees an area light
/// directly: their noise is the light's edge against the background, the same for every
/// light sampler, and it would swamp the comparison.
std::vector<bool> light_pixels(const RenderScene& s) {
  int w = s.settings.width, h = s.settings.height;
  std::vector<bool> hit(size_t(w) * h, false), out(size_t(w) * h, false);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (Vec2 o : {Vec2{0, 0}, Vec2{1, 0}, Vec2{0, 1}, Vec2{1, 1}, Vec2{0.5f, 0.5f}}) {
        Ray r = s.camera->generate_ray({float(x) + o.x, float(y) + o.y}, {0.5f, 0.5f}, 0.5f);
        auto hh = s.accel.intersect(r, HitScope::SurfacesAndLights);
        if (hh && hh->light >= 0) hit[size_t(y) * w + x] = true;
      }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          if (hit[size_t(yy) * w + xx]) out[size_t(y) * w + x] = true;
        }
  return out;
}

/// Per-pixel variance from two renders, leaving out the pixels in `skip`; the object
/// variance is over pixels where the sss AOV carries most of the beauty (the subsurface
/// objects) when the image has one.
Noise noise_of(const Image& a, const Image& b, double seconds, const std::vector<bool>& skip) {
  Noise n;
  n.seconds = seconds;
  int sss = a.channel_index("sss.G");
  double sum = 0, osum = 0, msum = 0;
  long count = 0, ocount = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (skip[size_t(y) * a.width + x]) continue;
      const float *pa = a.pixel(x, y), *pb = b.pixel(x, y);
      double d = 0;
      for (int c = 0; c < 3; ++c) d += (double(pa[c]) - pb[c]) * (double(pa[c]) - pb[c]) / 2;
      d /= 3;
      sum += d;
      msum += (pa[1] + pb[1]) / 2;
      ++count;
      if (sss >= 0 && pa[sss] > 0.5f * pa[1] && pb[sss] > 0.5f * pb[1]) {
        osum += d;
        ++ocount;
      }
    }
  n.variance = sum / double(count);
  n.object_variance = ocount ? osum / double(ocount) : 0;
  n.mean = msum / double(count);
  return n;
}

std::string g_images;  // --images: where to write the first render of each configuration

/// Two renders of `s` with seeds 11 and 12: their noise and mean CPU seconds; the first
/// is written as `name`.png under --images.
Noise measure(RenderScene& s, const std::vector<bool>& skip, const std::string& name) {
  FrameOptions fo;
  fo.threads = g_threads;
  s.settings.seed = 11;
  double t0 = bench::process_cpu_seconds();
  Image a = render_frame(s, fo);
  s.settings.seed = 12;
  Image b = render_frame(s, fo);
  double t2 = bench::process_cpu_seconds();
  if (!g_images.empty()) write_display_png(g_images + "/" + name + ".png", a, DisplayTransform(ColorDesc{}));
  return noise_of(a, b, (t2 - t0) / 2, skip);
}

void print_row(const char* name, const Noise& n, const Noise& base, bool object) {
  double eff = 1 / (n.variance * n.seconds), base_eff = 1 / (base.variance * base.seconds);
  std::printf("  %-34s  mean %.4f  variance %.3e  cpu %6.2f s  variance ratio %6.2fx  efficiency %6.2fx", name, n.mean,
              n.variance, n.seconds, base.variance / n.variance, eff / base_eff);
  if (object && n.object_variance > 0) {
    double oeff = 1 / (n.object_variance * n.seconds), obase = 1 / (base.object_variance * base.seconds);
    std::printf("  | objects: variance ratio %6.2fx  efficiency %6.2fx", base.object_variance / n.object_variance,
                oeff / obase);
  }
  std::printf("\n");
}

/// Nanoseconds per call of sample() + pdf() of one light from random points (one thread).
double sample_ns(const Light& light) {
  Pcg32 rng(3);
  const int n = 2000000;
  float sink = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    Vec3 p{rng.uniform() * 4 - 2, rng.uniform() * 1.5f, rng.uniform() * 4 - 2};
    if (auto s = light.sample(p, {rng.uniform(), rng.uniform()})) sink += s->pdf + light.pdf(p, s->wi, s->dist);
  }
  double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n;
  if (sink == 1234.5f) std::printf(" ");  // keeps the loop
  return ns;
}

void print_sampling_costs() {
  LightDesc q;
  q.type = LightType::Quad;
  q.corner = {-1, 2, -0.5f};
  q.edge_u = {2, 0, 0};
  q.edge_v = {0, 0, 1};
  Light rect(q, nullptr), area(q, nullptr);
  area.set_area_sampling_only(true);
  LightDesc sd;
  sd.type = LightType::Sphere;
  sd.center = {0, 3, 0};
  sd.radius = 0.5f;
  Light sphere(sd, nullptr);
  double base = sample_ns(area);
  std::printf(
      "light sample + pdf, ns per call (one thread): quad by area %.1f, by solid angle %.1f (%.2fx), "
      "sphere cone %.1f\n",
      base, sample_ns(rect), sample_ns(rect) / base, sample_ns(sphere));
}

}  // namespace

int main(int argc, char** argv) {
  int w = 320, h = 180, spp = 16, ew = 240, eh = 135, espp = 32;
  bool example = true;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--res" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &w, &h);
    else if (a == "--spp" && i + 1 < argc)
      spp = std::atoi(argv[++i]);
    else if (a == "--example-res" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &ew, &eh);
    else if (a == "--example-spp" && i + 1 < argc)
      espp = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      g_threads = std::atoi(argv[++i]);
    else if (a == "--no-example")
      example = false;
    else if (a == "--images" && i + 1 < argc)
      g_images = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: bench_lights [--res WxH] [--spp N] [--threads N] [--example-res WxH] "
                   "[--example-spp N] [--no-example] [--images DIR]\n");
      return 2;
    }
  }
  try {
    print_sampling_costs();
    std::printf("examples/08_many_lights: 100 lights (67 quads, 33 spheres, powers over 2 decades), %dx%d, %d spp:\n",
                w, h, spp);
    Noise base;
    Shot lights_shot = load_shot(std::string(kSourceDir) + "/examples/08_many_lights/shot.json");
    lights_shot.render.width = w;
    lights_shot.render.height = h;
    lights_shot.render.spp = spp;
    auto lights_scene = build_render_scene(lights_shot, 1, [](const std::string& p) { return read_image(p); });
    std::vector<bool> skip = light_pixels(*lights_scene);
    for (LightSampling t : {LightSampling::Uniform, LightSampling::Power, LightSampling::Bvh}) {
      lights_scene->settings.light_sampler = t;
      lights_scene->commit_lights();
      Noise n = measure(*lights_scene, skip, std::string("lights100_") + light_sampling_name(t));
      if (t == LightSampling::Uniform) base = n;
      print_row(light_sampling_name(t), n, base, false);
    }
    if (!example) return 0;

    std::string path = std::string(kSourceDir) + "/examples/04_subsurface/shot.json";
    Shot shot = load_shot(path);
    shot.render.width = ew;
    shot.render.height = eh;
    shot.render.spp = espp;
    auto scene = build_render_scene(shot, shot.render.frame_start, [](const std::string& p) { return read_image(p); });
    std::printf("\nexamples/04_subsurface, %dx%d, %d spp (objects: pixels whose beauty is mostly subsurface):\n", ew,
                eh, espp);
    std::vector<bool> example_skip = light_pixels(*scene);
    struct Config {
      const char *name, *file;
      LightSampling sampler;
      bool env_nee, area_only;
    };
    const Config configs[] = {
        {"before: uniform, env sampled, area", "before", LightSampling::Uniform, true, true},
        {"+ constant env left to BSDF", "env_bsdf", LightSampling::Uniform, false, true},
        {"+ spherical rectangles", "sph_rect", LightSampling::Uniform, false, false},
        {"+ light BVH (the default)", "bvh", LightSampling::Bvh, false, false},
        {"power instead of BVH", "power", LightSampling::Power, false, false},
    };
    Noise first;
    for (const Config& c : configs) {
      scene->settings.light_sampler = c.sampler;
      scene->sample_constant_environment = c.env_nee;
      for (Light& l : scene->lights) l.set_area_sampling_only(c.area_only);
      scene->commit_lights();
      Noise n = measure(*scene, example_skip, std::string("subsurface_") + c.file);
      if (&c == &configs[0]) first = n;
      print_row(c.name, n, first, true);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_lights: %s\n", e.what());
    return 1;
  }
  return 0;
}
