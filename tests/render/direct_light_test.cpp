// Direct lighting: light sampling and BSDF sampling estimate the same integral, and both
// match closed forms for a sphere light and a distant light over a diffuse floor.
#include <gtest/gtest.h>

#include <cmath>

#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

constexpr float kAlbedo = 0.7f;

std::unique_ptr<RenderScene> lit_floor(const LightDesc& light, DirectStrategy st, uint64_t seed) {
  auto s = test::empty_scene(40, 30, 16, 40, {0, 4, 6});
  s->strategy = st;
  s->settings.seed = seed;
  s->settings.max_depth = 1;  // direct light only: the closed forms are single-bounce
  MaterialDesc m;
  m.albedo = Rgb(kAlbedo);
  test::add_mesh(*s, test::floor_square(20), test::add_material(*s, m));
  s->accel.commit();
  test::add_light(*s, light);
  return s;
}

LightDesc quad_light() {
  LightDesc l;
  l.type = LightType::Quad;
  l.corner = {-1, 2, -1};
  l.edge_u = {2, 0, 0};  // cross(edge_u, edge_v) = -y: emits downwards, onto the floor
  l.edge_v = {0, 0, 2};
  l.color = Rgb(1, 0.8f, 0.6f);
  l.intensity = 3;
  return l;
}

LightDesc sphere_light() {
  LightDesc l;
  l.type = LightType::Sphere;
  l.center = {0, 6, 0};
  l.radius = 1.5f;
  l.intensity = 5;
  return l;
}

TEST(DirectLight, LightAndBsdfSamplingAgreeForAQuadLight) {
  Image mis = render_frame(*lit_floor(quad_light(), DirectStrategy::Mis, 1), {});
  Image light = render_frame(*lit_floor(quad_light(), DirectStrategy::LightOnly, 2), {});
  Image bsdf = render_frame(*lit_floor(quad_light(), DirectStrategy::BsdfOnly, 3), {});
  // The floor under the light is lit (the comparisons below are not between black images).
  EXPECT_GT(light.pixel(20, 20)[1], 0.1f);
  EXPECT_GT(bsdf.pixel(20, 20)[1] + mis.pixel(20, 20)[1], 0.2f);
  for (int c = 0; c < 3; ++c) {
    auto d1 = test::channel_difference(light, bsdf, c, false);
    auto d2 = test::channel_difference(mis, light, c, false);
    EXPECT_NEAR(d1.mean, 0, 4 * d1.std_error) << "light vs bsdf, channel " << c;
    EXPECT_NEAR(d2.mean, 0, 4 * d2.std_error) << "mis vs light, channel " << c;
  }
  // On a small light MIS has far less variance than BSDF sampling alone (the spread of
  // the difference of two renders with different seeds measures it).
  LightDesc small = quad_light();
  small.corner = {-0.1f, 2, -0.1f};
  small.edge_u = {0.2f, 0, 0};
  small.edge_v = {0, 0, 0.2f};
  small.intensity = 300;
  auto spread = [&](DirectStrategy st) {
    return test::channel_difference(render_frame(*lit_floor(small, st, 21), {}),
                                    render_frame(*lit_floor(small, st, 22), {}), 1, false);
  };
  EXPECT_LT(spread(DirectStrategy::Mis).std_error, 0.5 * spread(DirectStrategy::BsdfOnly).std_error);
}

/// Radiance leaving a diffuse floor point p (normal +y) lit by a sphere light that is
/// wholly above its horizon: albedo/pi * E, E = pi L sin^2(alpha) cos(theta).
float sphere_closed_form(const LightDesc& l, Vec3 p) {
  Vec3 w = l.center - p;
  float d2 = length_squared(w);
  float cos_theta = w.y / std::sqrt(d2);
  return kAlbedo * l.intensity * (l.radius * l.radius / d2) * cos_theta;
}

/// Floor point seen through the centre of pixel (x, y), or false if the ray misses.
bool floor_point(const RenderScene& s, int x, int y, Vec3& p) {
  Ray r = s.camera->generate_ray({x + 0.5f, y + 0.5f}, {0.5f, 0.5f}, 0.5f);
  if (r.d.y >= 0) return false;
  p = r.o + r.d * (-r.o.y / r.d.y);
  return std::abs(p.x) < 19 && std::abs(p.z) < 19;
}

TEST(DirectLight, SphereLightMatchesClosedFormForEveryStrategy) {
  LightDesc l = sphere_light();
  for (auto st : {DirectStrategy::Mis, DirectStrategy::LightOnly, DirectStrategy::BsdfOnly}) {
    auto s = lit_floor(l, st, 4);
    Image img = render_frame(*s, {});
    test::MeanVar diff;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        Vec3 p;
        // Only pixels whose whole filter footprint lies on the floor.
        if (!floor_point(*s, x, y, p) || img.pixel(x, y)[3] < 1) continue;
        diff.add(img.pixel(x, y)[1] - sphere_closed_form(l, p));
      }
    ASSERT_GT(diff.n, 200);
    EXPECT_NEAR(diff.mean, 0, 4 * diff.std_error()) << "strategy " << int(st);
  }
}

TEST(DirectLight, DistantLightGivesItsIrradiance) {
  LightDesc l;
  l.type = LightType::Distant;
  l.direction = {0, -1, 0};
  l.angle_degrees = 0;  // delta light: noise-free
  l.intensity = 2;
  auto s = lit_floor(l, DirectStrategy::Mis, 5);
  Image img = render_frame(*s, {});
  // Centre pixel: fully on the floor; radiance = albedo/pi * E.
  EXPECT_NEAR(img.pixel(20, 15)[0], kAlbedo / kPi * 2, 1e-5);
}

TEST(DirectLight, AngularDistantLightKeepsItsIrradiance) {
  LightDesc l;
  l.type = LightType::Distant;
  l.direction = {0, -1, 0};
  l.angle_degrees = 10;
  l.intensity = 2;
  for (auto st : {DirectStrategy::Mis, DirectStrategy::BsdfOnly}) {
    auto s = lit_floor(l, st, 6);
    Image img = render_frame(*s, {});
    test::MeanVar mv;
    for (int y = 18; y < 30; ++y)
      for (int x = 0; x < 40; ++x) mv.add(img.pixel(x, y)[0]);
    // The light's radiance is set so that a facing plane receives exactly E: the cosine
    // integral over a cap of angular radius h is pi sin^2(h).
    double expect = kAlbedo / kPi * 2;
    EXPECT_NEAR(mv.mean, expect, 4 * mv.std_error() + 1e-5) << "strategy " << int(st);
  }
}

}  // namespace
}  // namespace dermis

namespace dermis {
namespace {

TEST(CheckerAlbedo, AlbedoAovFollowsTheUvChecker) {
  auto s = test::empty_scene(32, 32, 4, 40, {0, 4, 0.001f});
  MaterialDesc m;
  TextureDesc checker;
  checker.kind = TextureDesc::Kind::Checker;
  checker.checker = CheckerDesc{2, Rgb(0.9f, 0.1f, 0.1f), Rgb(0.1f, 0.1f, 0.9f)};
  m.albedo.texture = checker;
  TriangleMesh f = test::floor_square(1);
  // UVs spanning [0,1]^2 over the square: the checker has 2 x 2 squares.
  f.corner_uvs = {{0, 0}, {1, 1}, {1, 0}, {0, 0}, {0, 1}, {1, 1}};
  test::add_mesh(*s, f, test::add_material(*s, m));
  s->accel.commit();
  s->settings.aovs = {"albedo"};
  Image img = render_frame(*s, {});
  int a = img.channel_index("albedo.R");
  // Pixels well inside each quadrant show that square's colour; the quadrants alternate.
  float q00 = img.pixel(8, 8)[a], q10 = img.pixel(24, 8)[a], q01 = img.pixel(8, 24)[a], q11 = img.pixel(24, 24)[a];
  EXPECT_NEAR(q00, q11, 1e-6);
  EXPECT_NEAR(q10, q01, 1e-6);
  EXPECT_NEAR(std::abs(q00 - q10), 0.8f, 1e-5);
}

}  // namespace
}  // namespace dermis

namespace dermis {
namespace {

/// A coarse icosphere (80 faces) with smooth vertex normals, lit from +x by a delta distant
/// light, seen from +z: the terminator runs down the middle of the image.
Image coarse_sphere(bool offset) {
  auto s = test::empty_scene(48, 48, 4, 30, {0, 0, 5});
  s->settings.max_depth = 1;
  s->settings.aovs = {"N"};
  s->terminator_offset = offset;
  TriangleMesh m = test::icosphere(1, 1);
  for (uint32_t i : m.indices) m.corner_normals.push_back(normalize(m.positions[i]));
  MaterialDesc d;
  d.albedo = Rgb(0.8f);
  test::add_mesh(*s, std::move(m), test::add_material(*s, d));
  s->accel.commit();
  LightDesc sun;
  sun.type = LightType::Distant;
  sun.angle_degrees = 0;
  sun.direction = {-1, 0, 0};
  sun.intensity = 3;
  test::add_light(*s, sun);
  return render_frame(*s, {});
}

/// Pixels whose shading normal faces the light (n.l > 0.05) but that render below half of
/// the Lambert value albedo E n.l / pi: the dark blotches of a self-shadowed terminator.
int dark_blotches(const Image& img, int& lit) {
  int N = img.channel_index("N.X"), dark = 0;
  lit = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float* p = img.pixel(x, y);
      if (p[3] < 1 || p[N] < 0.05f) continue;
      ++lit;
      if (p[1] < 0.5f * 0.8f * kInvPi * 3 * p[N]) ++dark;
    }
  return dark;
}

TEST(ShadowTerminator, CoarseSmoothSphereIsNotShadowedByItsOwnFacets) {
  int lit_off = 0, lit_on = 0;
  int without = dark_blotches(coarse_sphere(false), lit_off);
  int with = dark_blotches(coarse_sphere(true), lit_on);
  ASSERT_GT(lit_on, 200);
  EXPECT_GT(without, lit_off / 20) << "the scene does not show the artifact";
  EXPECT_EQ(with, 0) << "of " << lit_on << " lit pixels";
}

}  // namespace
}  // namespace dermis
