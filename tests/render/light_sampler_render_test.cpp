// Unbiasedness of next-event estimation with every light sampler (uniform, power, BVH)
// and every direct strategy (MIS, light sampling only, BSDF sampling only): a floor lit by
// one area light, a sun and a constant environment against closed forms; a white furnace
// where the constant environment is left to BSDF sampling; a sphere light in front of a
// quad light (lights occlude shadow rays as they stop BSDF rays); and a 100-light scene
// where all samplers agree with BSDF sampling alone.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "src/core/sampler.h"
#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

constexpr float kAlbedo = 0.6f;
constexpr double kPiD = std::numbers::pi;
constexpr LightSampling kSamplers[] = {LightSampling::Uniform, LightSampling::Power, LightSampling::Bvh};
constexpr DirectStrategy kStrategies[] = {DirectStrategy::Mis, DirectStrategy::LightOnly, DirectStrategy::BsdfOnly};

std::string label(LightSampling t, DirectStrategy st) {
  return std::string(light_sampling_name(t)) + " strategy " + std::to_string(int(st));
}

LightDesc quad_light(Vec3 corner, Vec3 eu, Vec3 ev, float intensity) {
  LightDesc l;
  l.type = LightType::Quad;
  l.corner = corner;
  l.edge_u = eu;
  l.edge_v = ev;
  l.intensity = intensity;
  l.color = Rgb(1, 0.8f, 0.6f);
  return l;
}

LightDesc sphere_light(Vec3 c, float r, float intensity) {
  LightDesc l;
  l.type = LightType::Sphere;
  l.center = c;
  l.radius = r;
  l.intensity = intensity;
  return l;
}

LightDesc sun_light() {
  LightDesc l;
  l.type = LightType::Distant;
  l.direction = normalize(Vec3{0.5f, -1, 0.3f});
  l.angle_degrees = 0;
  l.intensity = 0.8f;
  return l;
}

LightDesc constant_environment(float intensity) {
  LightDesc l;
  l.type = LightType::Environment;
  l.intensity = intensity;
  return l;
}

/// A diffuse floor seen from above at one bounce, with the given lights.
std::unique_ptr<RenderScene> floor_scene(const std::vector<LightDesc>& lights, LightSampling type, DirectStrategy st,
                                         uint64_t seed, int spp = 16) {
  auto s = test::empty_scene(40, 30, spp, 50, {0, 7, 4});
  s->strategy = st;
  s->settings.seed = seed;
  s->settings.max_depth = 1;
  s->settings.light_sampler = type;
  s->settings.filter = PixelFilter::Box;
  s->settings.filter_width = 1;
  MaterialDesc m;
  m.albedo = Rgb(kAlbedo);
  test::add_mesh(*s, test::floor_square(30), test::add_material(*s, m));
  s->accel.commit();
  for (const LightDesc& l : lights) test::add_light(*s, l);
  return s;
}

/// Lambert's irradiance from a polygon of unit radiance at p (normal +y), wholly above
/// the horizon: its projected solid angle. In double precision.
double polygon_psa(Vec3 p, const std::vector<Vec3>& poly) {
  using D3 = std::array<double, 3>;
  auto unit = [&](Vec3 q) {
    D3 v{double(q.x) - p.x, double(q.y) - p.y, double(q.z) - p.z};
    double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return D3{v[0] / l, v[1] / l, v[2] / l};
  };
  double sum = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    D3 a = unit(poly[i]), b = unit(poly[(i + 1) % poly.size()]);
    D3 g{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double gl = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    sum += std::atan2(gl, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * g[1] / gl;
  }
  return std::abs(sum) / 2;
}

/// Projected solid angle of an area light at floor point p (normal +y).
double light_psa(const LightDesc& l, Vec3 p) {
  if (l.type == LightType::Quad)
    return polygon_psa(p, {l.corner, l.corner + l.edge_u, l.corner + l.edge_u + l.edge_v, l.corner + l.edge_v});
  Vec3 w = l.center - p;
  double d2 = double(length_squared(w));
  return kPiD * double(l.radius) * l.radius / d2 * (w.y / std::sqrt(d2));
}

/// Green radiance leaving floor point p: albedo/pi times the irradiance of the area light
/// (which hides the environment behind it), the sun (unless the area light shadows it;
/// left out when `sun` is false: BSDF sampling alone cannot find a delta light) and the
/// environment.
double floor_radiance(const LightDesc& area, Vec3 p, bool with_sun) {
  Light light(area, nullptr);
  double L_area = light.radiance().g, L_env = 0.25;
  double psa = light_psa(area, p);
  LightDesc sun = sun_light();
  Vec3 to_sun = -sun.direction;
  // The area light shadows the sun where a ray towards the sun meets its emitting side.
  Rgb Le;
  bool shadowed = light.intersect(Ray{p, to_sun}, Le).has_value();
  double E = kPiD * L_env + (L_area - L_env) * psa + (shadowed || !with_sun ? 0.0 : sun.intensity * to_sun.y);
  return kAlbedo / kPiD * E;
}

/// The closed form averaged over a pixel (4 x 4 positions; the filter is a 1-pixel box),
/// or a negative value if some of the pixel does not see the floor directly.
double pixel_reference(const RenderScene& s, const LightDesc& area, int x, int y, bool with_sun = true) {
  double sum = 0;
  Light light(area, nullptr);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      Ray r = s.camera->generate_ray({x + (i + 0.5f) / 4, y + (j + 0.5f) / 4}, {0.5f, 0.5f}, 0.5f);
      Rgb Le;
      if (r.d.y >= 0 || light.intersect(r, Le)) return -1;
      Vec3 p = r.o + r.d * (-r.o.y / r.d.y);
      if (std::abs(p.x) > 29 || std::abs(p.z) > 29) return -1;
      sum += floor_radiance(area, p, with_sun);
    }
  return sum / 16;
}

void expect_floor_matches_closed_form(const LightDesc& area, uint64_t seed) {
  std::vector<LightDesc> lights = {area, sun_light(), constant_environment(0.25f)};
  for (LightSampling type : kSamplers)
    for (DirectStrategy st : kStrategies) {
      auto s = floor_scene(lights, type, st, seed++);
      Image img = render_frame(*s, {});
      test::MeanVar diff;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          double ref = pixel_reference(*s, area, x, y, st != DirectStrategy::BsdfOnly);
          if (ref < 0) continue;
          diff.add(img.pixel(x, y)[1] - ref);
        }
      ASSERT_GT(diff.n, 600) << label(type, st);
      EXPECT_NEAR(diff.mean, 0, 4 * diff.std_error()) << label(type, st);
    }
}

TEST(LightSamplerRender, RectangleLightSunAndEnvironmentMatchClosedForm) {
  expect_floor_matches_closed_form(quad_light({-1.5f, 1.2f, -1}, {2, 0, 0}, {0, 0, 1.5f}, 3), 100);
}

TEST(LightSamplerRender, ParallelogramLightSunAndEnvironmentMatchClosedForm) {
  expect_floor_matches_closed_form(quad_light({-1.5f, 1.2f, -1}, {2, 0, 0}, {0.8f, 0, 1.5f}, 3), 200);
}

TEST(LightSamplerRender, SphereLightSunAndEnvironmentMatchClosedForm) {
  expect_floor_matches_closed_form(sphere_light({-0.5f, 1.5f, 0}, 0.6f, 4), 300);
}

TEST(LightSamplerRender, ClosedFormTestSeesATwoPercentError) {
  // The same comparison against a reference 2 % too bright must fail: the margins above
  // are tight enough to see a bias of that size.
  LightDesc area = quad_light({-1.5f, 1.2f, -1}, {2, 0, 0}, {0, 0, 1.5f}, 3);
  auto s = floor_scene({area, sun_light(), constant_environment(0.25f)}, LightSampling::Bvh, DirectStrategy::Mis, 1);
  Image img = render_frame(*s, {});
  test::MeanVar diff;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      double ref = pixel_reference(*s, area, x, y);
      if (ref >= 0) diff.add(img.pixel(x, y)[1] - 1.02 * ref);
    }
  EXPECT_GT(std::abs(diff.mean), 4 * diff.std_error());
}

TEST(LightSamplerRender, WhiteFurnaceWithAnotherLightStaysOne) {
  // A white convex sphere in a constant environment of radiance 1 reflects exactly 1.
  // With a second light present the environment is not light-sampled at all (BSDF
  // sampling alone must find it); the quad faces away from the sphere, so it adds nothing
  // and rays pass through its back.
  for (LightSampling type : kSamplers)
    for (DirectStrategy st : kStrategies) {
      auto s = test::empty_scene(40, 40, 8);
      s->strategy = st;
      s->settings.light_sampler = type;
      MaterialDesc m;
      m.albedo = Rgb(1);
      test::add_mesh(*s, test::icosphere(1, 3), test::add_material(*s, m));
      s->accel.commit();
      test::add_light(*s, constant_environment(1));
      test::add_light(*s, quad_light({-1, 3, -1}, {0, 0, 2}, {2, 0, 0}, 5));  // emits up (+y)
      ASSERT_FALSE(nee_light(s->lights, 0));
      Image img = render_frame(*s, {});
      test::MeanVar mv;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
          if (img.pixel(x, y)[3] == 1) mv.add(img.pixel(x, y)[1]);
      ASSERT_GT(mv.n, 300);
      EXPECT_NEAR(mv.mean, 1.0, 4 * mv.std_error() + 1e-5) << label(type, st);
    }
}

/// Mean of the green difference of two renders over every pixel, with its standard error.
test::DiffStats compare(const RenderScene& a, const RenderScene& b) {
  return test::channel_difference(render_frame(a, {}), render_frame(b, {}), 1, false);
}

TEST(LightSamplerRender, LightsInFrontOfLightsAgreeAcrossStrategies) {
  // A sphere light hangs below a quad light: from the floor it hides part of the quad and
  // of the environment. BSDF rays stop at the sphere; shadow rays to the quad and the
  // environment must stop there too, or light sampling would disagree. (No delta light:
  // BSDF sampling alone cannot find one.)
  std::vector<LightDesc> lights = {quad_light({-1, 2.5f, -1}, {2, 0, 0}, {0, 0, 2}, 2),
                                   sphere_light({0.2f, 1.4f, 0}, 0.5f, 1), constant_environment(0.3f)};
  for (LightSampling type : kSamplers) {
    auto bsdf = floor_scene(lights, type, DirectStrategy::BsdfOnly, 400, 32);
    auto light = floor_scene(lights, type, DirectStrategy::LightOnly, 401, 32);
    auto mis = floor_scene(lights, type, DirectStrategy::Mis, 402, 32);
    auto d1 = compare(*light, *bsdf), d2 = compare(*mis, *bsdf);
    EXPECT_NEAR(d1.mean, 0, 4 * d1.std_error) << light_sampling_name(type) << ": light vs bsdf";
    EXPECT_NEAR(d2.mean, 0, 4 * d2.std_error) << light_sampling_name(type) << ": mis vs bsdf";
  }
}

/// 100 small quads and spheres of varied power over a floor, with a dim constant sky.
std::vector<LightDesc> hundred_lights() {
  std::vector<LightDesc> v;
  Pcg32 rng(5);
  for (int i = 0; i < 100; ++i) {
    float x = float(i % 10) - 4.5f, z = float(i / 10) - 4.5f;
    float intensity = 5 + 200 * rng.uniform() * rng.uniform();
    if (i % 3 == 0)
      v.push_back(sphere_light({x, 1 + 0.5f * rng.uniform(), z}, 0.08f, intensity));
    else
      v.push_back(quad_light({x - 0.1f, 1.2f, z - 0.1f}, {0.2f, 0, 0}, {0, 0, 0.2f}, intensity * 0.5f));
  }
  v.push_back(constant_environment(0.05f));
  return v;
}

TEST(LightSamplerRender, HundredLightsAgreeForEverySampler) {
  std::vector<LightDesc> lights = hundred_lights();
  // BSDF sampling alone uses no light sampler: the reference the samplers must agree with.
  auto bsdf = floor_scene(lights, LightSampling::Uniform, DirectStrategy::BsdfOnly, 500, 64);
  Image ref = render_frame(*bsdf, {});
  for (LightSampling type : kSamplers) {
    auto s = floor_scene(lights, type, DirectStrategy::Mis, 501 + uint64_t(type), 16);
    auto d = test::channel_difference(render_frame(*s, {}), ref, 1, false);
    EXPECT_NEAR(d.mean, 0, 4 * d.std_error) << light_sampling_name(type);
  }
}

}  // namespace
}  // namespace dermis
