// Images of the probe estimator (King, Kulla, Conty, Fajardo 2013) against the area-sampling
// reference estimator of the same BSSRDF (shading/bssrdf/reference.h), on shapes where
// curvature and thinness matter at the profile's scale (tests/render/sss_shapes.h): per-region
// means agree within 4 standard errors for every probe option, still and under motion blur
// (rigid instance and deforming mesh), the combinations generated here. The reference itself
// returns a flat slab's albedo, does not depend on how it weights triangles or on how many
// hits are shaded, and is deterministic. Negative controls: Cycles' radial disk weights (the
// r_disk / r factor dropped) disagree beyond 6 standard errors on the curved shapes, and
// `probe_axes: normal` misses the wall of a concave corner.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "src/render/renderer.h"
#include "tests/render/sss_shapes.h"
#include "tests/render/test_scenes.h"

namespace dermis {
namespace {

using test::MeanVar;
using test::RegionStats;
using test::SssMotion;
using test::SssShape;
using test::SssVariant;

// Tiny images; the reference shades each of its samples (probe_hits all), whose cost is
// dominated by finding the triangles near the shading point, so it takes many per point.
// With 16 x 64 entry points per pixel its noise is a few times below the probes' at 64 spp
// (bench_sss_reference), so the margins are mostly the probes' own standard errors.
constexpr int kRes = 16;
constexpr int kProbeSpp = 64;
constexpr int kRefSpp = 16;
constexpr int kRefSamples = 64;

SssVariant reference_variant(ProbeHits hits = ProbeHits::all) {
  SssVariant v;
  v.estimator = SubsurfaceEstimator::reference;
  v.hits = hits;
  v.reference_samples = kRefSamples;
  return v;
}

Image render(SssShape shape, SssMotion motion, const SssVariant& v, int spp, int res = kRes, uint64_t seed = 1) {
  test::SssRender r;
  r.width = r.height = res;
  r.spp = spp;
  r.seed = seed;
  return render_frame(*test::sss_shape_scene(shape, motion, v, r), {});
}

std::string describe(const MeanVar& d, const MeanVar& ref) {
  return "probe - reference = " + std::to_string(d.mean) + " +- " + std::to_string(d.std_error()) +
         " (z = " + std::to_string(d.std_error() > 0 ? d.mean / d.std_error() : 0.0) +
         "), reference mean = " + std::to_string(ref.mean);
}


class ReferenceAgreement : public testing::TestWithParam<SssShape> {};

TEST_P(ReferenceAgreement, EveryProbeOptionAgreesWithTheReferenceStillAndMoving) {
  const SssShape shape = GetParam();
  for (int mi = 0; mi < int(SssMotion::count); ++mi) {
    const SssMotion motion = SssMotion(mi);
    Image ref = render(shape, motion, reference_variant(), kRefSpp);
    for (const test::ProbeOptionCase& o : test::kProbeOptionCases) {
      SssVariant v;
      v.axes = o.axes;
      v.hits = o.hits;
      v.channels = o.channels;
      v.adaptive_normal_probability = o.adaptive_normal_probability;
      v.channel_weights = o.channel_weights;
      // One hit per probe, and the normal axis alone (1 / |n . n_i| weights where a small
      // sphere turns parallel to n), are the noisy options: four times the samples. A probe
      // per channel: twice that (its tangent probes' tails in dark regions).
      bool noisy = o.hits == ProbeHits::one || o.axes == ProbeAxes::normal;
      int spp = noisy ? 4 * kProbeSpp : kProbeSpp;
      // The normal axis alone has a variance that diverges (logarithmically, at a sphere's
      // rim as seen along n): its standard error over the image depends on the few samples
      // that land there. With the probes drawn only where the set can be (RgbProfile::
      // truncated), more of them do on the 1-mfp sphere, and at 4x its error sat at the
      // power bound (4 SE = 0.019 against 0.015 in red); twice that.
      if (o.axes == ProbeAxes::normal) spp *= 2;
      if (o.channels == ProbeChannels::each) spp *= 2;
      // Uniform channel choice with p_n 3/4 (the seed's): on the moving fin its image error
      // sat at the 15 % power bound (4 SE = 0.0050 against 0.0049 in blue); twice the samples.
      if (o.channel_weights == ChannelWeights::uniform) spp *= 2;
      Image probe = render(shape, motion, v, spp);
      std::string combo = std::string(test::shape_name(shape)) + " " + test::motion_name(motion) + " " + o.name;
      RegionStats all = test::image_stats(probe, ref);
      if (shape == SssShape::corner && o.axes == ProbeAxes::normal) {
        // `normal` probes never hit surfaces parallel to the normal: the floor near the
        // corner misses the light entering through the wall beside it (documented bias).
        for (int c = 0; c < 2; ++c)
          EXPECT_LT(all.diff[c].mean, -6 * all.diff[c].std_error())
              << combo << " channel " << c << ": " << describe(all.diff[c], all.b[c]);
        continue;
      }
      std::vector<RegionStats> regions = test::region_stats(probe, ref, shape);
      for (int c = 0; c < 3; ++c) {
        const MeanVar& d = all.diff[c];
        EXPECT_LE(std::abs(d.mean), 4 * d.std_error())
            << combo << " image, channel " << c << ": " << describe(d, all.b[c]);
        // Power: the whole image resolves a bias of 15 % (the negative control below shows
        // what it sees on curved shapes).
        EXPECT_LT(4 * d.std_error(), 0.15 * all.b[c].mean) << combo << " image, channel " << c;
        for (size_t b = 0; b < regions.size(); ++b) {
          const MeanVar& db = regions[b].diff[c];
          EXPECT_LE(std::abs(db.mean), 4 * db.std_error())
              << combo << " region " << b << " channel " << c << ": " << describe(db, regions[b].b[c]);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, ReferenceAgreement,
                         testing::Values(SssShape::sphere_1mfp, SssShape::sphere_3mfp, SssShape::sphere_10mfp,
                                         SssShape::fin, SssShape::corner, SssShape::head),
                         [](const testing::TestParamInfo<SssShape>& i) { return test::shape_name(i.param); });

TEST(ReferenceNegativeControl, RadialDiskWeightsDisagreeWithTheReferenceOnCurvedShapes) {
  // Cycles' disk BSSRDF divides the radial profile at the 3D distance r by the radial density
  // at the disk radius: larger than the exact weight by r / r_disk. The test has the power to
  // see it on every curved shape, in every channel.
  for (SssShape shape : {SssShape::sphere_1mfp, SssShape::sphere_3mfp, SssShape::sphere_10mfp, SssShape::head}) {
    Image ref = render(shape, SssMotion::still, reference_variant(), kRefSpp);
    SssVariant radial;
    radial.radial_disk_weight = true;
    // The radial weights are heavy-tailed (r / r_disk is unbounded): four times the samples.
    RegionStats all = test::image_stats(render(shape, SssMotion::still, radial, 4 * kProbeSpp), ref);
    for (int c = 0; c < 3; ++c)
      EXPECT_GT(all.diff[c].mean, 6 * all.diff[c].std_error())
          << test::shape_name(shape) << " channel " << c << ": " << describe(all.diff[c], all.b[c]);
  }
}

TEST(ReferenceEstimator, FlatSlabReturnsItsAlbedo) {
  // A Lambert-bounded plane under a distant light of irradiance pi straight down returns
  // radiance albedo x pi / pi = albedo everywhere (the profile integrates to the albedo over
  // the plane): a closed form that involves no probe. The plane is 4 x 4, seen from above
  // across its central 1 x 1 (farther than Rmax from its edges), in cells of about two shape
  // lengths d, and in cells of twenty (the whole profile on a few triangles: Burley's 1 / r
  // peak is then the polar strategy's to sample).
  for (int n : {64, 4}) {
    SCOPED_TRACE("cells " + std::to_string(n) + " x " + std::to_string(n));
    MaterialDesc m;
    m.name = "sss";
    m.type = MaterialType::Subsurface;
    m.albedo = Rgb(0.7f, 0.56f, 0.42f);
    m.subsurface.set_single(LobeKind::burley, Rgb(0.05f, 0.045f, 0.04f));
    m.subsurface.boundary = BoundaryKind::lambert;
    auto s = test::empty_scene(16, 16, 32, 6, {0, 10, 0.001f});
    s->settings.max_depth = 1;
    int mat = test::add_material(*s, m);
    s->materials[size_t(mat)].subsurface.estimator = SubsurfaceEstimator::reference;
    s->materials[size_t(mat)].subsurface.reference_samples = 16;
    TriangleMesh plane;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) plane.positions.push_back({-2 + 4.0f * i / n, 0, -2 + 4.0f * j / n});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 2, d = a + n + 1;
        plane.indices.insert(plane.indices.end(), {a, c, b, a, d, c});  // facing +y
      }
    test::add_mesh(*s, std::move(plane), mat);
    s->accel.commit();
    LightDesc sun;
    sun.type = LightType::Distant;
    sun.direction = {0, -1, 0};
    sun.angle_degrees = 0;
    sun.intensity = kPi;
    test::add_light(*s, sun);
    ASSERT_GT(s->materials[size_t(mat)].profile_at({}, m.albedo.value).rmax(), 0.5f);
    ASSERT_LT(s->materials[size_t(mat)].profile_at({}, m.albedo.value).rmax(), 1.4f);
    Image img = render_frame(*s, {});
    for (int c = 0; c < 3; ++c) {
      MeanVar e;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) e.add(img.pixel(x, y)[c] - m.albedo.value[c]);
      EXPECT_NEAR(e.mean, 0, 4 * e.std_error()) << "channel " << c;
      // Power: 2 % of the albedo; 6 % on the coarse cells, the reference's worst case (a
      // uniform point across a triangle twenty shape lengths wide, half of the time).
      EXPECT_LT(4 * e.std_error(), (n > 8 ? 0.02 : 0.06) * m.albedo.value[c]) << "channel " << c;
    }
  }
}

TEST(ReferenceEstimator, TriangleWeightsAndShadedHitsDoNotChangeWhatItEstimates) {
  // Triangles by area alone (g = 1) and by the profile's bound, all samples shaded or one
  // chosen by weight: four unbiased estimators of the same image.
  const SssShape shape = SssShape::sphere_1mfp;
  Image ref = render(shape, SssMotion::still, reference_variant(), kRefSpp);
  SssVariant area = reference_variant(), one = reference_variant(ProbeHits::one),
             area_one = reference_variant(ProbeHits::one);
  area.reference_area_only = area_one.reference_area_only = true;
  // Plain area sampling is far noisier: more samples per shading point.
  area.reference_samples = area_one.reference_samples = 4 * kRefSamples;
  for (const SssVariant* v : {&area, &one, &area_one}) {
    RegionStats all = test::image_stats(render(shape, SssMotion::still, *v, kRefSpp, kRes, 2), ref);
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(std::abs(all.diff[c].mean), 4 * all.diff[c].std_error())
          << "area only " << v->reference_area_only << " one hit " << (v->hits == ProbeHits::one) << " channel " << c
          << ": " << describe(all.diff[c], all.b[c]);
      // The power to see a bias of 15 %.
      EXPECT_LT(4 * all.diff[c].std_error(), 0.15 * all.b[c].mean)
          << "area only " << v->reference_area_only << " one hit " << (v->hits == ProbeHits::one) << " channel " << c;
    }
  }
}

TEST(ReferenceEstimator, SameImageAtAnyThreadCountUnderMotion) {
  for (SssMotion motion : {SssMotion::rigid, SssMotion::deforming}) {
    test::SssRender r;
    r.width = r.height = 12;
    r.spp = 4;
    FrameOptions one, two;
    one.threads = 1;
    two.threads = 2;
    two.tile_size = 4;
    Image a = render_frame(*test::sss_shape_scene(SssShape::head, motion, reference_variant(), r), one);
    Image b = render_frame(*test::sss_shape_scene(SssShape::head, motion, reference_variant(), r), two);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0)
        << test::motion_name(motion);
    double sum = 0;
    for (float p : a.pixels) sum += p;
    EXPECT_GT(sum, 0) << "the head is lit through the reference";
  }
}

TEST(ReferenceEstimator, ShotMaterialsCarryTheEstimatorButNeverTheTestSwitches) {
  MaterialDesc d;
  d.type = MaterialType::Subsurface;
  d.subsurface.estimator = SubsurfaceEstimator::reference;
  d.subsurface.reference_samples = 7;
  Material m = make_material(d);
  EXPECT_EQ(m.subsurface.estimator, SubsurfaceEstimator::reference);
  EXPECT_EQ(m.subsurface.reference_samples, 7);
  EXPECT_FALSE(m.subsurface.test.radial_disk_weight);
  EXPECT_FALSE(m.subsurface.test.reference_area_only);
  EXPECT_EQ(make_material(MaterialDesc{}).subsurface.estimator, SubsurfaceEstimator::probe);
}

}  // namespace
}  // namespace dermis
