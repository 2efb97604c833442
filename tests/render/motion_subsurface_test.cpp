// Subsurface probes at the camera ray's time on moving geometry, statistically: a thin slab
// translating across the open shutter, lit only on its rear face, shows light on its front
// face only through probes that reach the rear face at the same time. The same motion made
// as a rigid instance (quaternion steps) and as a deforming mesh must give the same image.
#include <gtest/gtest.h>

#include <cmath>

#include "src/render/renderer.h"
#include "tests/render/test_scenes.h"
#include "tests/support/stats.h"

namespace dermis {
namespace {

/// A box [-w, w] x [-w, w] x [-d, d] with outward-facing triangles, shifted by `dx`.
TriangleMesh slab(float dx, float w = 0.6f, float d = 0.04f) {
  TriangleMesh m;
  m.name = "slab";
  for (int i = 0; i < 8; ++i) m.positions.push_back({dx + ((i & 1) ? w : -w), (i & 2) ? w : -w, (i & 4) ? d : -d});
  m.indices = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
               2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  return m;
}

enum class Motion { Still, RigidInstance, Deforming };

/// The slab moving from x = -0.5 to +0.5 over the shutter (or still at x = 0), seen from +z,
/// under a distant light travelling +z: only the rear face (normal -z) is lit.
std::unique_ptr<RenderScene> moving_slab(Motion motion, uint64_t seed) {
  auto s = test::empty_scene(40, 10, 64, 12, {0, 0, 4});
  s->settings.seed = seed;
  s->settings.max_depth = 1;  // direct light at the probe exits only
  s->settings.aovs = {"sss"};
  CameraDesc cam;
  cam.fov_degrees = 12;
  cam.camera_to_world = Transform::look_at({0, 0, 4}, {0, 0, 0}, {0, 1, 0});
  bool open = motion != Motion::Still;
  s->camera = std::make_unique<Camera>(cam, 40, 10, MotionInterval{0, 1}, open);
  MaterialDesc m;
  m.name = "thin";
  m.type = MaterialType::Subsurface;
  m.albedo = Rgb(0.8f, 0.6f, 0.4f);
  m.subsurface.set_single(LobeKind::gaussian, Rgb(0.08f, 0.06f, 0.04f));
  m.subsurface.boundary = BoundaryKind::lambert;
  int mat = test::add_material(*s, m);
  if (motion == Motion::Still) {
    s->accel.add(slab(0));
  } else if (motion == Motion::RigidInstance) {
    Trs a, b;
    a.translate = {-0.5f, 0, 0};
    b.translate = {0.5f, 0, 0};
    s->accel.add_instance(slab(0), {a, b});
  } else {
    TriangleMesh d = slab(-0.5f);
    d.motion_positions = {slab(0.5f).positions};
    s->accel.add(std::move(d));
  }
  test::set_material(*s, 0, mat);
  s->accel.commit();
  LightDesc sun;
  sun.type = LightType::Distant;
  sun.direction = {0, 0, 1};
  sun.angle_degrees = 0;
  sun.intensity = 3;
  test::add_light(*s, sun);
  return s;
}

/// Per band of 4 columns: the mean over the band's pixels of a - b in `channel` (or of a
/// alone when b is null), with its standard error from the pixels' spread.
std::vector<test::MeanVar> bands(const Image& a, const Image* b, int channel) {
  std::vector<test::MeanVar> out(size_t(a.width / 4));
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      out[size_t(x / 4)].add(double(a.pixel(x, y)[channel]) - (b ? double(b->pixel(x, y)[channel]) : 0.0));
  return out;
}

TEST(MotionSubsurface, ProbesFollowARigidInstanceAsTheyFollowTheSameDeformingMesh) {
  Image rigid = render_frame(*moving_slab(Motion::RigidInstance, 1), {});
  Image deform = render_frame(*moving_slab(Motion::Deforming, 2), {});
  Image still = render_frame(*moving_slab(Motion::Still, 3), {});
  int sss = rigid.channel_index("sss.R");
  ASSERT_GE(sss, 0);
  for (int c = 0; c < 3; ++c) {
    std::vector<test::MeanVar> diff = bands(rigid, &deform, sss + c);
    std::vector<test::MeanVar> moving = bands(rigid, nullptr, sss + c);
    std::vector<test::MeanVar> vs_still = bands(rigid, &still, sss + c);
    for (size_t b = 0; b < diff.size(); ++b) {
      // The instance and the deforming mesh agree everywhere within their noise.
      EXPECT_NEAR(diff[b].mean, 0, 4 * diff[b].std_error()) << "channel " << c << " band " << b;
    }
    // The front face glows through the slab wherever the slab passes during the shutter:
    // also in the bands that only the moving slab covers, part of the time (|x| in 0.65 ..
    // 1.05; the still slab ends at 0.6), and nowhere it never goes (|x| > 1.25).
    const double px_per_unit = rigid.height / (2 * 4 * std::tan(6 * kPi / 180));
    int partial = 0, never = 0;
    for (size_t b = 0; b < diff.size(); ++b) {
      double x = std::abs((4.0 * double(b) + 2 - rigid.width / 2.0) / px_per_unit);
      if (x > 0.65 && x < 1.05) {
        ++partial;
        EXPECT_GT(moving[b].mean, 6 * moving[b].std_error()) << "channel " << c << " band " << b;
        EXPECT_GT(vs_still[b].mean, 6 * vs_still[b].std_error()) << "channel " << c << " band " << b;
      } else if (x > 1.25) {
        ++never;
        EXPECT_EQ(moving[b].mean, 0) << "channel " << c << " band " << b;
      } else if (x < 0.3) {
        EXPECT_GT(moving[b].mean, 6 * moving[b].std_error()) << "channel " << c << " band " << b;
      }
    }
    EXPECT_GE(partial, 2);
    EXPECT_GE(never, 2);
  }
}

}  // namespace
}  // namespace dermis
