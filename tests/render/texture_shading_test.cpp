// Textured shading against closed forms: albedo blur of a black/white step on a flat slab
// (the expected image is the step convolved with the profile, exactly, for every blur), a
// constant albedo that renders the same for every blur, and bump mapping (the bumped normal
// of a height ramp, the lighting it drives on diffuse and subsurface materials, and no change
// at all with a bump scale of 0).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <algorithm>

#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

/// White (a) where u < 0.5, black (b) elsewhere: point sampled, ignores the footprint.
class StepTexture final : public Texture {
 public:
  StepTexture(Rgb a, Rgb b) : a_(a), b_(b) {}
  Rgb rgb(const TextureContext& c) const override { return c.uv.x < 0.5f ? a_ : b_; }
  float scalar(const TextureContext& c) const override { return rgb(c).r; }

 private:
  Rgb a_, b_;
};

/// h(u, v) = u: a height ramp.
class RampTexture final : public Texture {
 public:
  Rgb rgb(const TextureContext& c) const override { return Rgb(c.uv.x); }
  float scalar(const TextureContext& c) const override { return c.uv.x; }
};

/// h(u, v) = 0.5 + 0.5 sin(2 pi k u): ripples.
class RippleTexture final : public Texture {
 public:
  Rgb rgb(const TextureContext& c) const override { return Rgb(scalar(c)); }
  float scalar(const TextureContext& c) const override { return 0.5f + 0.5f * std::sin(2 * kPi * 12 * c.uv.x); }
};

constexpr float kHalf = 4;  // the slab spans [-4, 4] in x and z; u = (x + 4) / 8, v = (z + 4) / 8

/// A box [-4, 4] x [-3, 0] x [-4, 4] with outward faces; its top face carries UVs.
TriangleMesh uv_slab() {
  TriangleMesh m;
  m.name = "slab";
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? kHalf : -kHalf, (i & 2) ? 0.0f : -3.0f, (i & 4) ? kHalf : -kHalf});
  // Top (y = 0) first: triangles 0 and 1, counter-clockwise seen from +y.
  m.indices = {2, 6, 7, 2, 7, 3, 0, 1, 5, 0, 5, 4, 0, 4, 6, 0, 6, 2,
               1, 3, 7, 1, 7, 5, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
  auto uv = [](Vec3 p) { return Vec2{(p.x + kHalf) / (2 * kHalf), (p.z + kHalf) / (2 * kHalf)}; };
  for (size_t i = 0; i < m.indices.size(); ++i) m.corner_uvs.push_back(uv(m.positions[m.indices[i]]));
  return m;
}

/// Camera straight down at the origin from height `h`, image +x = world +x.
std::unique_ptr<RenderScene> top_view(int w, int h, int spp, float fov, uint64_t seed) {
  auto s = test::empty_scene(w, h, spp, fov, {0, 2, 0});
  CameraDesc cam;
  cam.fov_degrees = fov;
  cam.camera_to_world = Transform::look_at({0, 2, 0}, {0, 0, 0}, {0, 0, -1});
  s->camera = std::make_unique<Camera>(cam, w, h);
  s->settings.seed = seed;
  s->settings.filter = PixelFilter::Box;
  s->settings.filter_width = 1;
  s->settings.max_depth = 1;
  return s;
}

void add(RenderScene& s, TriangleMesh mesh, Material m) {
  m.finalize();
  s.materials.push_back(m);
  test::add_mesh(s, std::move(mesh), int(s.materials.size() - 1));
}

/// World x where film position (fx, middle row) looks at the plane y = 0.
float world_x(const RenderScene& s, float fx) {
  Ray r = s.camera->generate_ray({fx, float(s.settings.height) / 2}, {0.5f, 0.5f}, 0.5f);
  return r.o.x + r.d.x * (-r.o.y / r.d.y);
}

// ---- albedo blur ----

constexpr float kSigma = 0.05f;  // Gaussian profile: standard deviation (scene units)
constexpr float kWhite = 0.9f;

Material blurred_step(float blur) {
  MaterialDesc d;
  d.type = MaterialType::Subsurface;
  d.subsurface.set_single(LobeKind::gaussian, Rgb(kSigma));
  d.subsurface.boundary = BoundaryKind::lambert;
  d.subsurface.albedo_blur = blur;
  Material m = make_material(d);
  m.albedo.texture = std::make_shared<StepTexture>(Rgb(kWhite), Rgb(0));
  return m;
}

/// The step rendered under a uniform environment of radiance 1 (48 x 16 pixels spanning
/// about 0.8 scene units, so the profile's Rmax of 0.19 is about 11 pixels).
Image render_step(const Material& m, uint64_t seed, std::unique_ptr<RenderScene>* keep = nullptr) {
  auto s = top_view(48, 16, 64, 6.4f, seed);
  s->settings.aovs = {"albedo"};
  add(*s, uv_slab(), m);
  s->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s, env);
  Image img = render_frame(*s, {});
  if (keep) *keep = std::move(s);
  return img;
}

/// Mass of the material's normalized profile (green channel) beyond a line at distance d >= 0
/// from the point: integral over r > d of R(r) 2 r acos(d / r) dr (the arc outside the line).
double beyond_line(const RgbProfile& p, double d) {
  double rmax = p.rmax(), sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    double r = d + (rmax - d) * (i + 0.5) / n;
    if (r <= d) continue;
    sum += p.channels[1].eval(float(r)) * 2 * r * std::acos(d / r);
  }
  return sum * (rmax - d) / n;
}

/// E[L(x)] for the step: white for x < 0 (u < 0.5). A(xo)^(1-b) A(xi)^b with A in {kWhite, 0}.
double expected_step(const RgbProfile& p, float blur, double x) {
  bool white = x < 0;
  double d = std::abs(x);
  double from_white = white ? 1 - beyond_line(p, d) : beyond_line(p, d);  // profile mass on the white side
  if (blur <= 0) return white ? kWhite : 0;
  if (blur >= 1) return kWhite * from_white;
  return white ? kWhite * from_white : 0;  // 0^(1-b) = 0 on the black side
}

TEST(AlbedoBlur, StepTextureMatchesItsConvolutionWithTheProfileForEveryBlur) {
  for (float blur : {0.0f, 0.5f, 1.0f}) {
    Material m = blurred_step(blur);
    std::unique_ptr<RenderScene> s;
    Image img = render_step(m, 7, &s);
    RgbProfile p = m.profile_at({}, Rgb(kWhite));
    int n_far = 0, n_edge_blurred = 0, n_checked = 0;
    test::MeanVar total;  // the whole row's sum, tails included
    double expected_total = 0;
    for (int x = 0; x < img.width; ++x) {
      // The column's pixels are independent estimates of the same value.
      test::MeanVar col;
      for (int y = 0; y < img.height; ++y) col.add(img.pixel(x, y)[1]);
      // A box-filtered pixel averages L over its width.
      double expected = 0;
      for (int k = 0; k < 32; ++k) expected += expected_step(p, blur, world_x(*s, float(x) + (k + 0.5f) / 32)) / 32;
      expected_total += expected;
      // why: where the expectation is below 1 % of white (the profile's far tail) few or no
      // samples land and the column's own spread underestimates its error; those columns are
      // checked in the row's total below instead.
      if (expected > 0.01 * kWhite || expected == 0) {
        ++n_checked;
        EXPECT_NEAR(col.mean, expected, 4 * col.std_error() + 1e-5) << "blur " << blur << " column " << x;
      }
      double xc = world_x(*s, float(x) + 0.5f);
      if (std::abs(xc) > 0.25) ++n_far;
      // Power: near the edge the blurred image is far (> 6 SE) from the sharp step.
      double sharp = xc < 0 ? kWhite : 0;
      if (blur > 0 && std::abs(xc) > 0.02 && std::abs(xc) < 0.05 && (blur >= 1 || xc < 0)) {
        ++n_edge_blurred;
        EXPECT_GT(std::abs(col.mean - sharp), 6 * col.std_error()) << "blur " << blur << " column " << x;
      }
    }
    for (int y = 0; y < img.height; ++y) {
      double row = 0;
      for (int x = 0; x < img.width; ++x) row += img.pixel(x, y)[1];
      total.add(row);
    }
    EXPECT_NEAR(total.mean, expected_total, 4 * total.std_error() + 1e-4) << "blur " << blur;
    EXPECT_GE(n_far, 8);
    EXPECT_GE(n_checked, img.width - 8);
    if (blur > 0) {
      EXPECT_GE(n_edge_blurred, 1);
    }
  }
}

TEST(AlbedoBlur, ConstantAlbedoRendersTheSameForEveryBlur) {
  auto constant = [](float blur) {
    MaterialDesc d;
    d.type = MaterialType::Subsurface;
    d.albedo = Rgb(0.8f, 0.5f, 0.3f);
    d.subsurface.set_single(LobeKind::burley, Rgb(0.06f, 0.04f, 0.02f));
    d.subsurface.albedo_blur = blur;
    return make_material(d);
  };
  Image b0 = render_step(constant(0), 1);
  for (float blur : {0.5f, 1.0f}) {
    Image b = render_step(constant(blur), 2);
    for (int c = 0; c < 3; ++c) {
      auto d = test::channel_difference(b, b0, c, false);
      EXPECT_NEAR(d.mean, 0, 4 * d.std_error) << "blur " << blur << " channel " << c;
    }
    // With the same seed only float rounding of the blend differs.
    Image same = render_step(constant(blur), 1);
    for (size_t i = 0; i < same.pixels.size(); ++i)
      ASSERT_NEAR(same.pixels[i], b0.pixels[i], 1e-4f * (1 + std::abs(b0.pixels[i]))) << "blur " << blur;
  }
}

TEST(AlbedoBlur, AlbedoAovIsTheShadingPointsAlbedo) {
  Material m = blurred_step(1);
  std::unique_ptr<RenderScene> s;
  Image img = render_step(m, 3, &s);
  int a = img.channel_index("albedo.G");
  ASSERT_GE(a, 0);
  for (int x = 0; x < img.width; ++x) {
    double xc = world_x(*s, float(x) + 0.5f);
    if (std::abs(xc) < 0.02) continue;  // a pixel straddling the edge averages both
    EXPECT_NEAR(img.pixel(x, 5)[a], xc < 0 ? kWhite : 0.0f, 1e-5f) << "column " << x;
  }
}

/// StepTexture that counts its lookups by filter.
class CountingStep final : public Texture {
 public:
  Rgb rgb(const TextureContext& c) const override {
    (c.filter == TextureFilter::fine ? fine : coarse).fetch_add(1, std::memory_order_relaxed);
    return c.uv.x < 0.5f ? Rgb(kWhite) : Rgb(0);
  }
  float scalar(const TextureContext& c) const override { return rgb(c).r; }
  mutable std::atomic<uint64_t> fine{0}, coarse{0};
};

TEST(AlbedoBlur, OneFineLookupPerCameraHitAndCoarseOnesAtProbeHitsOnlyWhenBlurred) {
  for (float blur : {0.0f, 0.5f}) {
    Material m = blurred_step(blur);
    auto counting = std::make_shared<CountingStep>();
    m.albedo.texture = counting;
    Image img = render_step(m, 5);  // max_depth 1: camera hits and their probe hits only
    const uint64_t samples = uint64_t(img.width) * uint64_t(img.height) * 64;
    // Every camera ray hits the slab; its albedo AOV and its scattering share one lookup.
    EXPECT_EQ(counting->fine.load(), samples) << "blur " << blur;
    // The probe hits' entry albedo: coarse, and not looked up when the blend ignores it.
    // With blur: one per hit of the white half's normal probes (p_n 3/4 of the samples there;
    // tangent probes miss a plane, and the black half's profile is inactive): 3/8 of them.
    if (blur > 0) {
      EXPECT_GT(counting->coarse.load(), samples / 4);
      EXPECT_LT(counting->coarse.load(), samples / 2);
    } else
      EXPECT_EQ(counting->coarse.load(), 0u);
  }
}

// ---- bump ----

/// A plane lit by a delta distant light arriving from (-sin a, cos a, 0): direct light only.
std::unique_ptr<RenderScene> lit_plane(Material m, uint64_t seed = 1, int spp = 4) {
  auto s = top_view(16, 16, spp, 10, seed);
  s->settings.aovs = {"N"};
  add(*s, uv_slab(), std::move(m));
  s->accel.commit();
  LightDesc sun;
  sun.type = LightType::Distant;
  sun.angle_degrees = 0;
  sun.direction = -normalize(Vec3{-0.5f, 1, 0});
  sun.intensity = 2;
  test::add_light(*s, sun);
  return s;
}

Material with_bump(MaterialKind kind, std::shared_ptr<const Texture> height, float scale) {
  MaterialDesc d;
  d.type = kind == MaterialKind::subsurface       ? MaterialType::Subsurface
           : kind == MaterialKind::coated_diffuse ? MaterialType::CoatedDiffuse
                                                  : MaterialType::Diffuse;
  d.albedo = Rgb(0.6f);
  d.subsurface.set_single(LobeKind::gaussian, Rgb(0.05f));
  d.subsurface.boundary = BoundaryKind::lambert;
  Material m = make_material(d);
  m.bump.texture = std::move(height);
  m.bump_scale = scale;
  return m;
}

TEST(Bump, HeightRampTiltsTheNormalAndTheLightingByTheClosedForm) {
  // h = u with u = (x + 4) / 8: dpdu = (8, 0, 0), so the bumped normal is (-s, 8, 0)
  // normalized for a bump scale s; the diffuse plane's radiance is albedo / pi E n'.l.
  const float s = 2;
  Vec3 n = normalize(Vec3{-s, 8, 0});
  Vec3 l = normalize(Vec3{-0.5f, 1, 0});
  Image img = render_frame(*lit_plane(with_bump(MaterialKind::diffuse, std::make_shared<RampTexture>(), s)), {});
  int N = img.channel_index("N.X");
  for (int y = 2; y < 14; y += 3)
    for (int x = 2; x < 14; x += 3) {
      const float* p = img.pixel(x, y);
      EXPECT_NEAR(p[N], n.x, 1e-4f);
      EXPECT_NEAR(p[N + 1], n.y, 1e-4f);
      EXPECT_NEAR(p[N + 2], n.z, 1e-4f);
      EXPECT_NEAR(p[1], 0.6f * kInvPi * 2 * dot(n, l), 1e-4f);
    }
}

TEST(Bump, SubsurfaceExitsAreLitThroughTheirBumpedNormals) {
  // A flat slab with the same tilt everywhere: every exit sees the light at n'.l, so the
  // Lambert-boundary slab returns albedo E n'.l / pi (the unbumped n.l differs by 8 %).
  const float s = 2;
  Vec3 n = normalize(Vec3{-s, 8, 0}), l = normalize(Vec3{-0.5f, 1, 0});
  auto scene = lit_plane(with_bump(MaterialKind::subsurface, std::make_shared<RampTexture>(), s), 1, 32);
  Image img = render_frame(*scene, {});
  test::MeanVar mv;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) mv.add(img.pixel(x, y)[1]);
  double expected = 0.6 * kInvPi * 2 * dot(n, l), flat = 0.6 * kInvPi * 2 * l.y;
  EXPECT_NEAR(mv.mean, expected, 4 * mv.std_error() + 1e-6 * expected);  // on a plane the weights are exact
  EXPECT_GT(std::abs(mv.mean - flat), 6 * mv.std_error()) << "too few samples to see the bump";
}

TEST(Bump, RipplesChangeEveryMaterialAndAZeroScaleChangesNothing) {
  for (MaterialKind kind : {MaterialKind::diffuse, MaterialKind::coated_diffuse, MaterialKind::subsurface}) {
    auto ripples = std::make_shared<RippleTexture>();
    Image none = render_frame(*lit_plane(with_bump(kind, nullptr, 0)), {});
    Image zero = render_frame(*lit_plane(with_bump(kind, ripples, 0)), {});
    Image bumped = render_frame(*lit_plane(with_bump(kind, ripples, 0.02f)), {});
    ASSERT_EQ(std::memcmp(none.pixels.data(), zero.pixels.data(), none.pixels.size() * sizeof(float)), 0)
        << "bump_scale 0 changed the image, material " << int(kind);
    // The ripples turn the normals: the N AOV differs everywhere but on the crests.
    int N = bumped.channel_index("N.X"), changed = 0;
    for (int y = 0; y < bumped.height; ++y)
      for (int x = 0; x < bumped.width; ++x) changed += std::abs(bumped.pixel(x, y)[N] - none.pixel(x, y)[N]) > 0.05f;
    EXPECT_GT(changed, bumped.width * bumped.height / 3) << "material " << int(kind);
    // And the beauty, beyond the noise of two seeds of the unbumped image.
    Image none2 = render_frame(*lit_plane(with_bump(kind, nullptr, 0), 2), {});
    double d_bump = 0, d_noise = 0;
    for (size_t i = 0; i < none.pixels.size(); i += size_t(none.nchannels())) {
      d_bump += std::pow(double(bumped.pixels[i + 1]) - none.pixels[i + 1], 2);
      d_noise += std::pow(double(none2.pixels[i + 1]) - none.pixels[i + 1], 2);
    }
    EXPECT_GT(d_bump, 4 * d_noise + 1e-6) << "material " << int(kind);
  }
}

TEST(PaintedCoatRoughness, ExitNormalizationAtAnyRoughnessIsTheQuadratureItself) {
  // With a painted coat roughness the exit lobe's normalization comes from its values at the
  // coat table's roughness nodes, interpolated as the table interpolates the coat: exact but
  // for float rounding (an interpolation between other nodes, or of the normalization
  // instead of its inverse, errs by 1e-4 to 1e-2 between nodes).
  for (float ior : {1.02f, 1.3f, 1.5f, 2.4f}) {
    for (bool fresnel : {false, true}) {
      Material m;
      m.kind = MaterialKind::subsurface;
      m.ior = ior;
      m.subsurface.boundary = fresnel ? SubsurfaceBoundary::fresnel(ior) : SubsurfaceBoundary::lambert();
      m.subsurface.coat = true;
      m.subsurface.coat_roughness.texture = std::make_shared<RampTexture>();
      m.finalize();
      double worst = 0;
      for (int i = 0; i <= 2000; ++i) {
        const DielectricCoat coat(float(i) / 2000, ior);
        const double exact = m.coat_exit_normalization_exact(coat);
        const double fast = m.coat_exit_normalization(coat);
        ASSERT_GT(exact, 0);
        worst = std::max(worst, std::abs(fast / exact - 1));
      }
      // why 1e-5: a few float roundings of sums of 64 terms near 1 (the two are the same
      // piecewise-linear function of roughness).
      EXPECT_LT(worst, 1e-5) << "ior " << ior << (fresnel ? " fresnel" : " lambert");
    }
  }
}

TEST(PaintedCoatRoughness, WhiteCoatedSlabReturnsWhatAWhiteCoatedDiffuseDoes) {
  // Under uniform light a white medium returns all that its coat lets in and the coat
  // reflects the rest, point by point: what a white coated-diffuse BSDF under the same
  // painted coat (ripples of roughness 0 to 1) returns, and never more than 1. A wrong
  // normalization of the exit lobe where the roughness is painted would show as a bias here.
  auto slab = [](MaterialType type, uint64_t seed) {
    auto s = top_view(32, 32, 64, 60, seed);
    s->settings.max_depth = 4;
    MaterialDesc d;
    d.type = type;
    d.albedo = Rgb(1);
    d.ior = 1.5f;
    // why narrow: a profile reaching the 3-deep slab's bottom (radius 0.3 and up) integrates
    // to more than one over its surface, and the medium returns more than 1 for that reason.
    d.subsurface.set_single(LobeKind::burley, Rgb(0.12f));
    d.subsurface.boundary = BoundaryKind::lambert;
    d.subsurface.coat = true;
    Material m = make_material(d);
    if (type == MaterialType::Subsurface)
      m.subsurface.coat_roughness.texture = std::make_shared<RippleTexture>();
    else
      m.roughness.texture = std::make_shared<RippleTexture>();
    add(*s, uv_slab(), m);
    s->accel.commit();
    LightDesc env;
    env.type = LightType::Environment;
    test::add_light(*s, env);
    return render_frame(*s, {});
  };
  Image a = slab(MaterialType::Subsurface, 1), b = slab(MaterialType::CoatedDiffuse, 2);
  for (int c = 0; c < 3; ++c) {
    auto d = test::channel_difference(a, b, c, true);
    ASSERT_GT(d.n, 500);
    EXPECT_NEAR(d.mean, 0, 4 * d.std_error) << "channel " << c;
    test::MeanVar mv;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) mv.add(a.pixel(x, y)[c]);
    EXPECT_LT(mv.mean, 1 + 4 * mv.std_error()) << "channel " << c;
    // Power: the test sees a gain of 2 %.
    EXPECT_LT(4 * d.std_error, 0.02) << "channel " << c;
  }
}

// ---- a point's inputs, looked up jointly ----

/// A smooth field of uv that joins every other such field (as image textures laid out alike
/// do) and counts the lookups that reach it jointly.
class JoinableField final : public Texture {
 public:
  explicit JoinableField(float k) : k_(k) {}
  Rgb rgb(const TextureContext& c) const override {
    const float x = scalar(c);
    return Rgb(x, 0.5f * x, 1.2f - x);  // blue above 1 where x is small: clamped
  }
  float scalar(const TextureContext& c) const override {
    return 0.5f + 0.6f * std::sin(k_ * c.uv.x + 2 * c.uv.y + (c.filter == TextureFilter::coarse ? 0.1f : 0.0f));
  }
  bool joins(const Texture& o) const override { return dynamic_cast<const JoinableField*>(&o) != nullptr; }
  void lookup_joint(const TextureContext& ctx, const TextureRequest* r, int n) const override {
    joined.fetch_add(n, std::memory_order_relaxed);
    Texture::lookup_joint(ctx, r, n);
  }
  mutable std::atomic<int> joined{0};

 private:
  float k_;
};

TEST(PointInputs, EachInputIsWhatItsOwnLookupGivesJoinedOrNot) {
  // Material::inputs_at looks a point's painted albedo, bump and coat roughness up in one
  // joint call where the textures join; every result must be what albedo_at,
  // shading_normal and the roughness input give alone, for any subset asked, and the
  // inputs not asked keep their constants.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u01(0, 1), e(-1, 1);
  for (MaterialKind kind : {MaterialKind::subsurface, MaterialKind::coated_diffuse, MaterialKind::diffuse})
    for (int joinable = 0; joinable < 2; ++joinable) {
      auto fa = std::make_shared<JoinableField>(3), fb = std::make_shared<JoinableField>(5),
           fr = std::make_shared<JoinableField>(7);
      Material m = with_bump(kind, joinable ? std::shared_ptr<const Texture>(fb)
                                            : std::make_shared<CheckerTexture>(4.0f, Rgb(0.2f), Rgb(0.9f)),
                             0.05f);
      m.albedo.texture = fa;
      m.subsurface.coat = true;
      (kind == MaterialKind::coated_diffuse ? m.roughness : m.subsurface.coat_roughness).texture = fr;
      m.finalize();
      int asked = 0;
      for (int i = 0; i < 300; ++i) {
        ShadingPoint sp;
        sp.ns = normalize(Vec3{e(rng), e(rng), 1});
        sp.dpdu = normalize(cross(sp.ns, Vec3{0, 1, 0})) * 2.0f;
        sp.dpdv = cross(sp.ns, sp.dpdu) * 0.5f;
        sp.uv = {u01(rng), u01(rng)};
        sp.duvdx = {0.01f * e(rng), 0.01f * e(rng)};
        sp.duvdy = {0.01f * e(rng), 0.01f * e(rng)};
        sp.has_uv_derivatives = i % 5 != 0;
        sp.filter = i % 2 ? TextureFilter::coarse : TextureFilter::fine;
        const FloatInput* rough = m.coat_roughness_input();
        for (unsigned which = 0; which <= Material::kAllInputs; ++which) {
          const Material::PointInputs in = m.inputs_at(sp, which);
          const Rgb a = which & Material::kAlbedo ? m.albedo_at(sp.texture()) : clamp_albedo(m.albedo.value);
          const Vec3 n = which & Material::kNormal ? m.shading_normal(sp) : sp.ns;
          const float r = !rough ? 0.0f
                          : which & Material::kRoughness ? std::clamp(rough->eval(sp.texture()), 0.0f, 1.0f)
                                                         : std::clamp(rough->value, 0.0f, 1.0f);
          ASSERT_EQ(std::memcmp(&in.albedo, &a, sizeof a), 0) << i << " " << which;
          ASSERT_EQ(std::memcmp(&in.normal, &n, sizeof n), 0) << i << " " << which;
          ASSERT_EQ(in.roughness, r) << i << " " << which;
          if (kind == MaterialKind::subsurface && (which & Material::kRoughness)) {
            EXPECT_EQ(m.subsurface_coat_at(in.roughness)->transmittance(0.6f),
                      m.subsurface_coat(sp.texture())->transmittance(0.6f));
          }
          // The textures that reach a joint call: all those asked when they join.
          const int n_join = bool(which & Material::kAlbedo) +
                             bool((which & Material::kNormal) && sp.has_uv_derivatives && joinable) +
                             bool((which & Material::kRoughness) && rough);
          asked += n_join >= 2 ? n_join : 0;
        }
      }
      EXPECT_EQ(fa->joined.load() + fb->joined.load() + fr->joined.load(), asked) << int(kind) << " " << joinable;
      if (kind != MaterialKind::diffuse || joinable) {  // a diffuse with a checker bump joins nothing
        EXPECT_GT(asked, 0);
      }
    }
}

TEST(CheckerTexture, ParityIsDefinedForUvsBeyondTheIntegerRange) {
  // floor(u * scale) of these UVs does not fit a long: the parity must still be defined
  // (no overflow) and keep alternating where integers are exact.
  CheckerTexture c(1e6f, Rgb(1), Rgb(0));
  auto at = [&](float u, float v) { return c.rgb(TextureContext{{u, v}, {}, {}}).r; };
  EXPECT_EQ(at(3e38f, 0), 1.0f);  // an even product
  EXPECT_EQ(at(0.5e-6f, 0), 1.0f);
  EXPECT_EQ(at(1.5e-6f, 0), 0.0f);
  EXPECT_EQ(at(-0.5e-6f, 0), 0.0f);
  EXPECT_EQ(at(1.5e-6f, 1.5e-6f), 1.0f);
}

}  // namespace
}  // namespace dermis
