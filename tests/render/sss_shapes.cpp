#include "tests/render/sss_shapes.h"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <string>

#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/quaternion.h"
#include "tests/render/test_scenes.h"

namespace dermis::test {

namespace {

/// Appends a rectangle origin + [0,1] u + [0,1] v as an nu x nv grid of quads, wound so
/// that its normal points along `outward`.
void add_rect(TriangleMesh& m, Vec3 origin, Vec3 u, Vec3 v, int nu, int nv, Vec3 outward) {
  uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) m.positions.push_back(origin + u * (float(i) / nu) + v * (float(j) / nv));
  bool flip = dot(cross(u, v), outward) < 0;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t a = base + uint32_t(j * (nu + 1) + i), b = a + 1, c = a + uint32_t(nu) + 2, d = a + uint32_t(nu) + 1;
      if (flip)
        m.indices.insert(m.indices.end(), {a, c, b, a, d, c});
      else
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
}

/// A closed L-shaped prism: a floor slab (top face y = 0, z in [0, L]) and a wall (front
/// face z = 0, y in [0, H]) meeting in a concave corner along the x axis, thickness T,
/// x in [-W, W], tessellated in cells of about `h`.
TriangleMesh corner_prism(float L, float H, float T, float W, float h) {
  TriangleMesh m;
  m.name = "corner";
  auto n = [h](float len) { return std::max(1, int(std::lround(len / h))); };
  Vec3 X{2 * W, 0, 0};
  // Sides, around the L cross-section.
  add_rect(m, {-W, -T, -T}, X, {0, 0, L + T}, n(2 * W), n(L + T), {0, -1, 0});  // bottom
  add_rect(m, {-W, -T, L}, X, {0, T, 0}, n(2 * W), n(T), {0, 0, 1});            // floor's end
  add_rect(m, {-W, 0, 0}, X, {0, 0, L}, n(2 * W), n(L), {0, 1, 0});             // floor's top
  add_rect(m, {-W, 0, 0}, X, {0, H, 0}, n(2 * W), n(H), {0, 0, 1});             // wall's front
  add_rect(m, {-W, H, -T}, X, {0, 0, T}, n(2 * W), n(T), {0, 1, 0});            // wall's top
  add_rect(m, {-W, -T, -T}, X, {0, H + T, 0}, n(2 * W), n(H + T), {0, 0, -1});  // back
  // The two L-shaped ends, each as two rectangles.
  for (float x : {-W, W}) {
    Vec3 out{x < 0 ? -1.0f : 1.0f, 0, 0};
    add_rect(m, {x, -T, -T}, {0, 0, L + T}, {0, T, 0}, n(L + T), n(T), out);
    add_rect(m, {x, 0, -T}, {0, 0, T}, {0, H, 0}, n(T), n(H), out);
  }
  return m;
}

/// The head cage of examples/05_moving_skin and its two ears, Catmull-Clark at level 2,
/// centred on the origin (built once: the tessellation is the slow part).
const std::vector<TriangleMesh>& head_meshes() {
  static std::once_flag once;
  static std::vector<TriangleMesh> meshes;
  std::call_once(once, [] {
    const char* src = std::getenv("DERMIS_SOURCE");
    std::string dir = std::string(src ? src : ".") + "/examples/05_moving_skin/meshes/";
    SubdivSettings s;
    s.level = 2;
    for (const char* name : {"head", "ear_l", "ear_r"}) {
      TriangleMesh m = Tessellator(read_cage_obj(dir + name + ".obj", name), s).evaluate();
      m.transform(Transform::translate({0, -0.55f, 0}));
      meshes.push_back(std::move(m));
    }
  });
  return meshes;
}

struct ShapeSetup {
  std::vector<TriangleMesh> meshes;
  float mfp;  ///< the red channel's mean free path (scene units)
  Vec3 eye, target;
  float fov;
  Vec3 light;  ///< direction the light travels
};

ShapeSetup setup_of(SssShape shape) {
  ShapeSetup s;
  s.eye = {0, 0, 4.5f};
  s.target = {0, 0, 0};
  s.fov = 30;
  s.light = normalize(Vec3{-1, -0.2f, -0.35f});  // from the right, a little above and in front
  switch (shape) {
    case SssShape::sphere_1mfp:
    case SssShape::sphere_3mfp:
    case SssShape::sphere_10mfp:
      s.meshes = {icosphere(1, 3)};
      s.mfp = shape == SssShape::sphere_1mfp ? 1.0f : shape == SssShape::sphere_3mfp ? 1 / 3.0f : 0.1f;
      break;
    case SssShape::fin: {
      // An ear-like lens 0.16 thick (about one red mean free path), lit from behind.
      TriangleMesh m = icosphere(1, 3);
      m.transform(Transform::scale({1, 0.75f, 0.08f}));
      s.meshes = {std::move(m)};
      s.mfp = 0.15f;
      s.light = normalize(Vec3{0.25f, -0.2f, 1});
      break;
    }
    case SssShape::corner:
      // Light enters through the wall's front face only (it travels slightly upwards: the
      // floor's top is in shadow); the floor near the corner glows through the wall.
      s.meshes = {corner_prism(0.8f, 0.8f, 0.3f, 0.5f, 0.08f)};
      s.mfp = 0.06f;
      s.eye = {0, 1.5f, 2.4f};
      s.target = {0, 0.2f, 0.25f};
      s.fov = 26;
      s.light = normalize(Vec3{0.3f, 0.05f, -1});
      break;
    case SssShape::head:
      s.meshes = head_meshes();
      s.mfp = 0.03f;
      s.eye = {1.3f, 0.25f, 2.3f};
      s.fov = 30;
      s.light = normalize(Vec3{-1, -0.3f, 0.25f});  // from the right, a little behind: the ear glows
      break;
    default:
      break;
  }
  return s;
}

}  // namespace

const char* shape_name(SssShape s) {
  switch (s) {
    case SssShape::sphere_1mfp:
      return "sphere_1mfp";
    case SssShape::sphere_3mfp:
      return "sphere_3mfp";
    case SssShape::sphere_10mfp:
      return "sphere_10mfp";
    case SssShape::fin:
      return "fin";
    case SssShape::corner:
      return "corner";
    case SssShape::head:
      return "head";
    default:
      return "?";
  }
}

const char* motion_name(SssMotion m) {
  switch (m) {
    case SssMotion::still:
      return "still";
    case SssMotion::rigid:
      return "rigid";
    case SssMotion::deforming:
      return "deforming";
    default:
      return "?";
  }
}

bool is_curved(SssShape s) {
  return s == SssShape::sphere_1mfp || s == SssShape::sphere_3mfp || s == SssShape::sphere_10mfp || s == SssShape::head;
}

std::unique_ptr<RenderScene> sss_shape_scene(SssShape shape, SssMotion motion, const SssVariant& v,
                                             const SssRender& r) {
  ShapeSetup su = setup_of(shape);
  auto s = empty_scene(r.width, r.height, r.spp, su.fov, su.eye);
  s->settings.seed = r.seed;
  s->settings.max_depth = 1;  // light at the exits only: the subsurface integral itself
  CameraDesc cam;
  cam.fov_degrees = su.fov;
  cam.camera_to_world = Transform::look_at(su.eye, su.target, {0, 1, 0});
  s->camera = std::make_unique<Camera>(cam, r.width, r.height, MotionInterval{0, 1}, motion != SssMotion::still);

  MaterialDesc md;
  md.name = "sss";
  md.type = MaterialType::Subsurface;
  md.albedo = Rgb(0.8f, 0.6f, 0.4f);
  md.subsurface.set_single(LobeKind::burley, Rgb(1, 0.5f, 0.25f) * su.mfp);
  md.subsurface.boundary = BoundaryKind::lambert;
  md.subsurface.options.axes = v.axes;
  md.subsurface.options.hits = v.hits;
  md.subsurface.options.channels = v.channels;
  md.subsurface.options.adaptive_normal_probability = v.adaptive_normal_probability;
  md.subsurface.options.channel_weights = v.channel_weights;
  int mat = add_material(*s, md);
  SubsurfaceParams& p = s->materials[size_t(mat)].subsurface;
  p.estimator = v.estimator;
  p.reference_samples = v.reference_samples;
  p.test.radial_disk_weight = v.radial_disk_weight;
  p.test.reference_area_only = v.reference_area_only;

  // Motion over the shutter: a slide with a turn about y (rigid, quaternion steps), or a slide
  // with a squash (a deforming mesh: per-step positions).
  Trs a, b;
  a.translate = {-0.15f, 0, 0};
  b.translate = {0.15f, 0.05f, 0};
  b.rotate = quat_from_axis_angle({0, 1, 0}, 30);
  std::vector<Transform> deform = {Transform::translate({-0.15f, 0, 0}),
                                   Transform::translate({0.15f, 0, 0}) * Transform::scale({1.15f, 0.85f, 1})};
  for (TriangleMesh m : su.meshes) {
    uint32_t id = 0;
    if (motion == SssMotion::rigid) {
      id = s->accel.add_instance(std::move(m), {a, b});
    } else {
      if (motion == SssMotion::deforming) m.transform_steps(deform);
      id = s->accel.add(std::move(m));
    }
    set_material(*s, id, mat);
  }
  s->accel.commit();
  LightDesc sun;
  sun.type = LightType::Distant;
  sun.direction = su.light;
  sun.angle_degrees = 0;
  sun.intensity = 3;
  add_light(*s, sun);
  return s;
}

std::vector<RegionStats> region_stats(const Image& a, const Image& b, SssShape shape) {
  std::vector<RegionStats> out(kSssRegions);
  // The corner's interesting direction is away from the corner line (image rows); the others
  // change across the light's direction (columns).
  bool rows = shape == SssShape::corner;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (a.pixel(x, y)[3] == 0 && b.pixel(x, y)[3] == 0) continue;
      int band = rows ? y * kSssRegions / a.height : x * kSssRegions / a.width;
      RegionStats& rs = out[size_t(band)];
      for (int c = 0; c < 3; ++c) {
        rs.diff[c].add(double(a.pixel(x, y)[c]) - double(b.pixel(x, y)[c]));
        rs.b[c].add(double(b.pixel(x, y)[c]));
      }
    }
  return out;
}

RegionStats image_stats(const Image& a, const Image& b) {
  RegionStats rs;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (a.pixel(x, y)[3] == 0 && b.pixel(x, y)[3] == 0) continue;
      for (int c = 0; c < 3; ++c) {
        rs.diff[c].add(double(a.pixel(x, y)[c]) - double(b.pixel(x, y)[c]));
        rs.b[c].add(double(b.pixel(x, y)[c]));
      }
    }
  return rs;
}

}  // namespace dermis::test
