// The subsurface integrator end to end: slab furnaces against their closed forms for every
// sampling option, probes at the ray's time on moving geometry, blurring across the meshes
// of one set (and not across sets), the sss AOV, and thread-count determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

/// An axis-aligned box with outward-facing triangles; `open_x` = -1 / +1 leaves out its
/// face at x = lo.x / x = hi.x (an asset split in two pieces has no faces at the cut).
TriangleMesh box(Vec3 lo, Vec3 hi, int open_x = 0) {
  TriangleMesh m;
  m.name = "box";
  m.positions = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                 {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
               2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
  if (open_x == 1) m.indices.erase(m.indices.begin() + 24, m.indices.begin() + 30);
  if (open_x == -1) m.indices.erase(m.indices.begin() + 30, m.indices.end());
  return m;
}

constexpr float kAlbedo = 0.7f;

MaterialDesc subsurface_material(BoundaryKind boundary = BoundaryKind::lambert) {
  MaterialDesc m;
  m.name = "sss";
  m.type = MaterialType::Subsurface;
  m.albedo = Rgb(kAlbedo, kAlbedo * 0.8f, kAlbedo * 0.6f);
  m.ior = 1.4f;
  m.subsurface.set_single(LobeKind::burley, Rgb(0.12f, 0.08f, 0.05f));
  m.subsurface.boundary = boundary;
  return m;
}

/// A slab 16 x 16 wide and 6 deep, top face at y = 0, seen from above by a narrow camera,
/// under a constant environment of radiance 1.
std::unique_ptr<RenderScene> slab_scene(const MaterialDesc& m, int spp = 8, uint64_t seed = 1) {
  auto s = test::empty_scene(24, 24, spp, 10, {0, 10, 0.001f});
  s->settings.seed = seed;
  s->settings.max_depth = 2;
  test::add_mesh(*s, box({-8, -6, -8}, {8, 0, 8}), test::add_material(*s, m));
  s->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s, env);
  return s;
}

/// Mean over the image of (rendered - expected) in `channel`, and its standard error.
test::MeanVar furnace_error(const RenderScene& s, const Image& img, int channel, float boundary_normalized_at_1) {
  test::MeanVar mv;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      Ray r = s.camera->generate_ray({x + 0.5f, y + 0.5f}, {0.5f, 0.5f}, 0.5f);
      float albedo = s.materials[0].albedo.value[channel];
      // Radiance leaving a semi-infinite slab under uniform light: albedo * B(cos theta_o).
      float expected = albedo * (boundary_normalized_at_1 < 0 ? 1.0f : s.materials[0].subsurface.boundary.eval(-r.d.y));
      mv.add(img.pixel(x, y)[channel] - expected);
    }
  return mv;
}

TEST(SubsurfaceFurnace, LambertSlabReturnsItsAlbedoForEverySamplingOption) {
  struct Case {
    const char* name;
    bool axes_mis, all_hits, lobes_mis, power;
    bool three_lobes;
    bool split = false;
    float normal_probability = ProbeOptions::kMaterialNormalProbability;
  };
  for (Case c :
       {Case{"default", true, true, true, false, false}, Case{"normal axis", false, true, true, false, false},
        Case{"split axes", true, true, true, false, false, true},
        Case{"split axes, power, one hit", true, false, true, true, false, true},
        Case{"one hit", true, false, true, false, false}, Case{"power", true, true, true, true, false},
        Case{"3 lobes mis", true, true, true, false, true}, Case{"3 lobes widest", true, true, false, false, true},
        Case{"3 lobes one hit", true, false, true, false, true},
        Case{"seed axes 1/4 1/4 1/2", true, true, true, false, false, false, ProbeOptions::kSeedNormalProbability},
        Case{"seed axes, one hit", true, false, true, false, false, false, ProbeOptions::kSeedNormalProbability},
        Case{"seed axes, power", true, true, true, true, false, false, ProbeOptions::kSeedNormalProbability}}) {
    MaterialDesc m = subsurface_material();
    m.subsurface.options.axes = c.split ? ProbeAxes::split : c.axes_mis ? ProbeAxes::mis : ProbeAxes::normal;
    m.subsurface.options.hits = c.all_hits ? ProbeHits::all : ProbeHits::one;
    m.subsurface.options.lobes = c.lobes_mis ? LobeSampling::mis : LobeSampling::widest;
    m.subsurface.options.heuristic = c.power ? MisHeuristic::power : MisHeuristic::balance;
    m.subsurface.options.normal_probability = c.normal_probability;
    if (c.three_lobes) {
      m.subsurface.lobes = {{LobeKind::gaussian, Rgb(0.5f), Rgb(0.02f)},
                            {LobeKind::gaussian, Rgb(0.3f), Rgb(0.1f)},
                            {LobeKind::cubic, Rgb(0.2f), Rgb(0.5f)}};
    }
    auto s = slab_scene(m, 64);
    Image img = render_frame(*s, {});
    for (int ch = 0; ch < 3; ++ch) {
      auto e = furnace_error(*s, img, ch, -1);
      EXPECT_NEAR(e.mean, 0, 4 * e.std_error()) << c.name << " channel " << ch;
      // The margin is tight enough to see a 2 % bias (5 % for the noisy `widest` baseline:
      // King et al.'s point is that lobe MIS beats it).
      EXPECT_LT(4 * e.std_error(), (c.lobes_mis ? 0.02 : 0.05) * kAlbedo) << c.name;
    }
  }
}

TEST(SubsurfaceFurnace, FresnelSlabMatchesTheNormalizedBoundaryClosedForm) {
  auto s = slab_scene(subsurface_material(BoundaryKind::fresnel));
  Image img = render_frame(*s, {});
  for (int ch = 0; ch < 3; ++ch) {
    auto e = furnace_error(*s, img, ch, 1);
    EXPECT_NEAR(e.mean, 0, 4 * e.std_error()) << "channel " << ch;
  }
}

TEST(SubsurfaceFurnace, SplitAxesAgreeWithTheSeedsAxisMisOnACurvedMesh) {
  // No closed form on a sphere of a few mean free paths: the two unbiased estimators must
  // agree within their standard errors, and `split` has the lower variance.
  auto sphere_scene = [](bool split, uint64_t seed) {
    MaterialDesc m = subsurface_material();
    m.subsurface.set_single(LobeKind::burley, Rgb(0.3f));
    if (split) m.subsurface.options.axes = ProbeAxes::split;
    m.subsurface.options.normal_probability = ProbeOptions::kSeedNormalProbability;
    auto s = test::empty_scene(24, 24, 32, 14, {0, 0, 6});
    s->settings.seed = seed;
    s->settings.max_depth = 2;
    test::add_mesh(*s, test::icosphere(0.7f, 4), test::add_material(*s, m));
    s->accel.commit();
    LightDesc env;
    env.type = LightType::Environment;
    test::add_light(*s, env);
    return s;
  };
  Image mis = render_frame(*sphere_scene(false, 1), {}), split = render_frame(*sphere_scene(true, 2), {});
  auto d = test::channel_difference(mis, split, 1, true);
  ASSERT_GT(d.n, 100);
  EXPECT_NEAR(d.mean, 0, 4 * d.std_error);
  auto spread = [&](bool sp) {
    return test::channel_difference(render_frame(*sphere_scene(sp, 3), {}), render_frame(*sphere_scene(sp, 4), {}), 1,
                                    true)
        .std_error;
  };
  EXPECT_LT(spread(true), spread(false));
}

TEST(SubsurfaceFurnace, InwardWoundMeshWithoutNormalsStillExitsOutwards) {
  // Exit points face out on the side the path entered from, whatever the winding.
  MaterialDesc m = subsurface_material();
  auto s = test::empty_scene(24, 24, 32, 10, {0, 10, 0.001f});
  s->settings.max_depth = 2;
  TriangleMesh b = box({-8, -6, -8}, {8, 0, 8});
  for (size_t i = 0; i < b.indices.size(); i += 3) std::swap(b.indices[i + 1], b.indices[i + 2]);
  test::add_mesh(*s, std::move(b), test::add_material(*s, m));
  s->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s, env);
  Image img = render_frame(*s, {});
  auto e = furnace_error(*s, img, 0, -1);
  EXPECT_NEAR(e.mean, 0, 4 * e.std_error());
}

TEST(SubsurfaceFurnace, SssAovIsTheWholeRadianceWithoutCoatAndZeroForDiffuse) {
  MaterialDesc m = subsurface_material();
  auto s = slab_scene(m, 4);
  s->settings.aovs = {"sss"};
  Image img = render_frame(*s, {});
  int c = img.channel_index("sss.R");
  ASSERT_GE(c, 0);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) EXPECT_EQ(img.pixel(x, y)[c], img.pixel(x, y)[0]);
  MaterialDesc d;
  auto sd = slab_scene(d, 4);
  sd->settings.aovs = {"sss"};
  Image di = render_frame(*sd, {});
  EXPECT_EQ(di.pixel(12, 12)[di.channel_index("sss.R")], 0.0f);
  EXPECT_GT(di.pixel(12, 12)[0], 0.1f);
}

TEST(SubsurfaceFurnace, SssAovLeavesOutTheCoatsReflection) {
  // A black medium under a coat: all the light is the coat's reflection, which the coat's
  // light samples find on both branches; none of it went through the medium, so the sss AOV
  // is zero while the beauty is not.
  MaterialDesc m = subsurface_material();
  m.albedo = Rgb(0);
  m.subsurface.coat = true;
  m.subsurface.coat_roughness = 0.3f;
  auto s = slab_scene(m, 4);
  s->settings.aovs = {"sss"};
  Image img = render_frame(*s, {});
  int c = img.channel_index("sss.R");
  ASSERT_GE(c, 0);
  test::MeanVar beauty;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(img.pixel(x, y)[c + k], 0.0f) << x << "," << y;
      beauty.add(img.pixel(x, y)[0]);
    }
  EXPECT_GT(beauty.mean, 8 * beauty.std_error());
}

TEST(Subsurface, ProbesAreTracedAtTheRayTime) {
  // The slab rises by 0.5 during the shutter; under motion blur every camera ray and its
  // probes see it at the same time, so the furnace still returns the albedo. Probes traced
  // at another time would land off the surface the camera ray hit and bias it.
  MaterialDesc m = subsurface_material();
  auto s = slab_scene(m, 16);
  RenderScene& r = *s;
  Accel moving;
  TriangleMesh b = box({-8, -6, -8}, {8, 0, 8});
  std::vector<Vec3> up = b.positions;
  for (auto& p : up) p.y += 0.5f;
  b.motion_positions = {up};
  moving.add(std::move(b));
  moving.set_probe_set(0, 0);
  moving.commit();
  // Swap in the moving slab and a shutter-open camera.
  auto s2 = test::empty_scene(24, 24, 16, 10, {0, 10, 0.001f});
  s2->materials = r.materials;
  s2->settings = r.settings;
  CameraDesc cam;
  cam.fov_degrees = 10;
  cam.camera_to_world = Transform::look_at({0, 10, 0.001f}, {0, 0, 0}, {0, 1, 0});
  s2->camera = std::make_unique<Camera>(cam, 24, 24, MotionInterval{0, 1}, true);
  TriangleMesh b2 = box({-8, -6, -8}, {8, 0, 8});
  b2.motion_positions = {up};
  s2->accel.add(std::move(b2));
  test::set_material(*s2, 0, 0);
  s2->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s2, env);
  // Direct check on the probe scene: a probe along -y at time t hits y = 0.5 t.
  for (float t : {0.0f, 0.25f, 0.8f}) {
    std::vector<Hit> hits;
    moving.probe(0, Ray{{0.3f, 3, 0.2f}, {0, -1, 0}, 0, 20, t}, hits);
    ASSERT_EQ(hits.size(), 2u) << t;  // top and bottom faces
    EXPECT_NEAR(3 - hits[0].t, 0.5f * t, 1e-4) << t;
  }
  Image img = render_frame(*s2, {});
  for (int ch = 0; ch < 3; ++ch) {
    auto e = furnace_error(*s2, img, ch, -1);
    EXPECT_NEAR(e.mean, 0, 4 * e.std_error()) << "channel " << ch;
  }
}

/// The slab as one mesh, or cut at x = 0 into two meshes in one set or in two sets.
std::unique_ptr<RenderScene> split_slab(int pieces, bool same_set, uint64_t seed) {
  MaterialDesc m = subsurface_material();
  m.subsurface.set_single(LobeKind::burley, Rgb(0.5f));  // a wide profile: the seam region is many pixels
  auto s = test::empty_scene(32, 16, 64, 20, {0, 10, 0.001f});
  s->settings.seed = seed;
  s->settings.max_depth = 2;
  int a = test::add_material(*s, m, 0), b = test::add_material(*s, m, same_set ? 0 : 1);
  if (pieces == 1) {
    test::add_mesh(*s, box({-8, -6, -8}, {8, 0, 8}), a);
  } else {
    test::add_mesh(*s, box({-8, -6, -8}, {0, 0, 8}, +1), a);
    test::add_mesh(*s, box({0, -6, -8}, {8, 0, 8}, -1), b);
  }
  s->accel.commit();
  // A quad light above; a cut between two sets removes the light arriving from across it.
  LightDesc q;
  q.type = LightType::Quad;
  q.corner = {-3, 4, -3};
  q.edge_u = {6, 0, 0};  // cross(edge_u, edge_v) = -y: emits down onto the slab
  q.edge_v = {0, 0, 6};
  q.intensity = 2;
  test::add_light(*s, q);
  return s;
}

TEST(Subsurface, OneSetBlursAcrossMeshesAndTwoSetsShowTheSeam) {
  Image one = render_frame(*split_slab(1, true, 1), {});
  Image same = render_frame(*split_slab(2, true, 2), {});
  Image apart = render_frame(*split_slab(2, false, 3), {});
  // The two columns beside the seam (x = 0 is the image centre; 0.22 units per pixel, the
  // profile's mean free path is 0.5).
  auto seam_diff = [](const Image& a, const Image& b) {
    test::MeanVar mv;
    for (int y = 0; y < a.height; ++y)
      for (int x = 15; x < 17; ++x) mv.add(a.pixel(x, y)[1] - b.pixel(x, y)[1]);
    return mv;
  };
  auto d_same = seam_diff(same, one), d_apart = seam_diff(apart, one);
  EXPECT_NEAR(d_same.mean, 0, 4 * d_same.std_error());
  // Two sets: light cannot cross the cut, so the seam is darker, far beyond the noise.
  EXPECT_LT(d_apart.mean, -6 * d_apart.std_error());
}

TEST(Subsurface, OneAndTwoThreadsAreBitIdentical) {
  MaterialDesc m = subsurface_material(BoundaryKind::fresnel);
  m.subsurface.coat = true;
  auto s = slab_scene(m, 4);
  FrameOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.tile_size = 5;
  Image a = render_frame(*s, one), b = render_frame(*s, two);
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace dermis

namespace dermis {
namespace {

/// The slab seen at `angle` degrees from its normal under a uniform environment of radiance 1.
Image oblique_slab(const MaterialDesc& m, float angle, uint64_t seed, int spp = 64) {
  float a = angle * kPi / 180;
  Vec3 eye{0, 10 * std::cos(a), 10 * std::sin(a)};
  auto s = test::empty_scene(24, 24, spp, 6, eye);
  s->settings.seed = seed;
  s->settings.max_depth = 4;
  test::add_mesh(*s, box({-8, -6, -8}, {8, 0, 8}), test::add_material(*s, m));
  s->accel.commit();
  LightDesc env;
  env.type = LightType::Environment;
  test::add_light(*s, env);
  return render_frame(*s, {});
}

TEST(SubsurfaceFurnace, WhiteCoatedSlabReturnsWhatAWhiteCoatedDiffuseDoesAndNeverMore) {
  // Under uniform light a white medium returns all that the coat lets in, T(mu_o), and the
  // coat reflects at most the rest: exactly what the white coated-diffuse BSDF with the same
  // coat returns. A coat that is not also applied to the light entering the medium would give
  // more than 1; so would next-event estimation at the coat weighed against another density
  // than the coat branch's continuation. Both estimators (the coat's branch is chosen by the
  // first probe pair's x, and the probes, or the reference's first pair, take the rest of
  // it rescaled).
  for (SubsurfaceEstimator estimator : {SubsurfaceEstimator::probe, SubsurfaceEstimator::reference}) {
    for (float angle : {0.0f, 60.0f}) {
      MaterialDesc sss = subsurface_material();
      sss.albedo = Rgb(1);
      sss.ior = 1.5f;
      sss.subsurface.coat = true;
      sss.subsurface.coat_roughness = 0.3f;
      sss.subsurface.estimator = estimator;
      MaterialDesc cd;
      cd.type = MaterialType::CoatedDiffuse;
      cd.albedo = Rgb(1);
      cd.roughness = 0.3f;
      cd.ior = 1.5f;
      // why more samples for the reference: its per-sample variance is many times the probes'
      // here.
      const int spp = estimator == SubsurfaceEstimator::reference ? 768 : 64;
      Image a = oblique_slab(sss, angle, 1, spp), b = oblique_slab(cd, angle, 2, spp);
      for (int c = 0; c < 3; ++c) {
        auto d = test::channel_difference(a, b, c, true);
        ASSERT_GT(d.n, 400);
        EXPECT_NEAR(d.mean, 0, 4 * d.std_error)
            << "angle " << angle << " channel " << c << " estimator " << int(estimator);
        test::MeanVar mv;
        for (int y = 0; y < a.height; ++y)
          for (int x = 0; x < a.width; ++x) mv.add(a.pixel(x, y)[c]);
        EXPECT_LT(mv.mean, 1 + 4 * mv.std_error()) << "angle " << angle << " channel " << c;
        // Power: the test sees a gain of 2 % (4 % with the noisier reference).
        EXPECT_LT(4 * d.std_error, estimator == SubsurfaceEstimator::reference ? 0.04 : 0.02) << "angle " << angle;
      }
    }
  }
}

/// The coat's reflection of a quad light in its mirror direction, 60 degrees off the normal
/// of the slab: `m` on the slab, one sample per pixel, one bounce; the beauty and the sss
/// AOV.
Image coat_highlight(const MaterialDesc& m, uint64_t seed) {
  const float a = 60 * kPi / 180;
  auto s = test::empty_scene(48, 48, 1, 6, {0, 10 * std::cos(a), 10 * std::sin(a)});
  s->settings.seed = seed;
  s->settings.max_depth = 1;
  s->settings.aovs = {"sss"};
  test::add_mesh(*s, box({-8, -6, -8}, {8, 0, 8}), test::add_material(*s, m));
  s->accel.commit();
  LightDesc quad;
  quad.type = LightType::Quad;
  quad.intensity = 4;
  const Vec3 centre{0, 3 * std::cos(a), -3 * std::sin(a)};
  quad.edge_u = {3, 0, 0};
  quad.edge_v = Vec3{0, std::sin(a), std::cos(a)} * 3.0f;  // emits along cross(u, v): towards the slab
  quad.corner = centre - quad.edge_u * 0.5f - quad.edge_v * 0.5f;
  test::add_light(*s, quad);
  return render_frame(*s, {});
}

TEST(SubsurfaceCoat, ItsHighlightConvergesAsACoatedDiffusesDoesWhicheverBranchThePathTakes) {
  // The reflection of a bright light in a glossy coat comes mostly from the coat's BSDF
  // strategy. A path continues through the coat with probability p_coat only (0.05 here:
  // a white medium under a coat of ior 1.5). Taken on that branch alone, divided by p_coat,
  // the highlight's variance was many times what the coat's own estimator gives. With both
  // strategies at every sample (the continuation on the coat branch, a ray of its own on the
  // subsurface branch), what the slab reflects at its surface (beauty - sss) is the
  // estimator of a coated-diffuse BSDF with a black base and the same coat: the same mean,
  // and the same variance within its standard error.
  MaterialDesc sss = subsurface_material();
  sss.albedo = Rgb(1);
  sss.ior = 1.5f;
  sss.subsurface.coat = true;
  sss.subsurface.coat_roughness = 0.15f;
  MaterialDesc cd;
  cd.type = MaterialType::CoatedDiffuse;
  cd.albedo = Rgb(0);
  cd.roughness = 0.15f;
  cd.ior = 1.5f;
  // Per pixel: one sample's green surface reflection, from two seeds; their squared
  // difference halved estimates the variance whatever the highlight's shape across pixels.
  auto surface = [](const Image& img, int x, int y) {
    int c = img.channel_index("sss.G");
    return double(img.pixel(x, y)[1]) - (c >= 0 ? double(img.pixel(x, y)[c]) : 0.0);
  };
  Image a1 = coat_highlight(sss, 1), a2 = coat_highlight(sss, 2);
  Image b1 = coat_highlight(cd, 3), b2 = coat_highlight(cd, 4);
  test::MeanVar mean_a, mean_b, var_a, var_b;
  for (int y = 0; y < a1.height; ++y)
    for (int x = 0; x < a1.width; ++x) {
      double p = surface(a1, x, y), q = surface(a2, x, y), r = surface(b1, x, y), t = surface(b2, x, y);
      mean_a.add(0.5 * (p + q));
      mean_b.add(0.5 * (r + t));
      var_a.add(0.5 * (p - q) * (p - q));
      var_b.add(0.5 * (r - t) * (r - t));
    }
  ASSERT_GT(mean_b.mean, 20 * mean_b.std_error());  // the highlight is there
  EXPECT_NEAR(mean_a.mean, mean_b.mean, 4 * std::hypot(mean_a.std_error(), mean_b.std_error()));
  EXPECT_NEAR(var_a.mean, var_b.mean, 4 * std::hypot(var_a.std_error(), var_b.std_error()))
      << "variance of the coat's reflection: coated subsurface " << var_a.mean << ", coated diffuse " << var_b.mean
      << " (means " << mean_a.mean << ", " << mean_b.mean << ")";
}

/// A sphere of radius 0.5 of `m` filling the view, lit by a distant light from the side and a
/// dim constant environment; `speck`: a tiny triangle of the same material (so of its set)
/// 40 units away, out of view, which stretches the set's bounds.
Image small_sphere(const MaterialDesc& m, bool speck, uint64_t seed) {
  auto s = test::empty_scene(80, 80, 4, 14, {0, 0, 5});
  s->settings.seed = seed;
  s->settings.max_depth = 2;
  int mat = test::add_material(*s, m);
  test::add_mesh(*s, test::icosphere(0.5f, 4), mat);
  if (speck) {
    TriangleMesh t;
    t.name = "speck";
    t.positions = {{0, 0, -40}, {0.01f, 0, -40}, {0, 0.01f, -40}};
    t.indices = {0, 1, 2};
    test::add_mesh(*s, t, mat);
  }
  s->accel.commit();
  LightDesc sun;
  sun.type = LightType::Distant;
  sun.direction = {1, 0.3f, 0.2f};
  sun.intensity = 3;
  test::add_light(*s, sun);
  LightDesc env;
  env.type = LightType::Environment;
  env.intensity = 0.2f;
  test::add_light(*s, env);
  return render_frame(*s, {});
}

TEST(SubsurfaceProbes, AreDrawnOnlyWhereTheSetCanBe) {
  // A Burley profile 40 times as wide as the sphere (Rmax about 20 d): probes drawn over the
  // whole profile mostly land where no surface of the set is. Truncated at the farthest the
  // set's bounds are from the shading point (RgbProfile::truncated), every probe is drawn
  // where the set can be: the same mean, less variance. A speck of the same set far away
  // stretches those bounds past Rmax, so that the same sphere is sampled over the whole
  // profile (what the estimator did before).
  MaterialDesc m = subsurface_material();
  m.subsurface.set_single(LobeKind::burley, Rgb(1.0f, 0.5f, 0.25f));
  test::MeanVar mean[2], var[2];
  for (int speck = 0; speck < 2; ++speck) {
    Image a = small_sphere(m, speck, 1), b = small_sphere(m, speck, 2);
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        if (a.pixel(x, y)[3] < 1 || b.pixel(x, y)[3] < 1) continue;  // the sphere's pixels
        double p = a.pixel(x, y)[0], q = b.pixel(x, y)[0];
        mean[speck].add(0.5 * (p + q));
        var[speck].add(0.5 * (p - q) * (p - q));
      }
  }
  ASSERT_GT(mean[0].n, 2500);
  EXPECT_NEAR(mean[0].mean, mean[1].mean, 4 * std::hypot(mean[0].std_error(), mean[1].std_error()));
  EXPECT_LT(var[0].mean + 4 * std::hypot(var[0].std_error(), var[1].std_error()), var[1].mean)
      << "per-sample variance in red, bounded set " << var[0].mean << ", stretched " << var[1].mean;
  std::printf("[ truncated probes ] red variance of a 4-spp pixel: %.4g (set bounds) against %.4g (whole profile)\n",
              var[0].mean, var[1].mean);
}

}  // namespace
}  // namespace dermis
