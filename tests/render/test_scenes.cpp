#include "tests/render/test_scenes.h"

#include <cmath>
#include <map>

#include "tests/support/stats.h"

namespace dermis::test {

TriangleMesh icosphere(float radius, int subdivisions) {
  const float t = (1 + std::sqrt(5.0f)) / 2;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<uint32_t> f = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                             4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                             6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (auto& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize(v[a] + v[b]));
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<uint32_t> nf;
    for (size_t i = 0; i < f.size(); i += 3) {
      uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      nf.insert(nf.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f = std::move(nf);
  }
  TriangleMesh m;
  m.name = "icosphere";
  for (auto& p : v) m.positions.push_back(p * radius);
  m.indices = f;
  return m;
}

TriangleMesh floor_square(float s) {
  TriangleMesh m;
  m.name = "floor";
  m.positions = {{-s, 0, -s}, {s, 0, -s}, {s, 0, s}, {-s, 0, s}};
  m.indices = {0, 2, 1, 0, 3, 2};  // counter-clockwise seen from +y
  return m;
}

std::unique_ptr<RenderScene> empty_scene(int width, int height, int spp, float fov, Vec3 eye) {
  auto s = std::make_unique<RenderScene>();
  s->settings.width = width;
  s->settings.height = height;
  s->settings.spp = spp;
  s->settings.max_depth = 8;
  CameraDesc cam;
  cam.fov_degrees = fov;
  cam.camera_to_world =
      Transform::look_at(eye, {0, 0, 0}, std::abs(eye.x) + std::abs(eye.z) > 0 ? Vec3{0, 1, 0} : Vec3{0, 0, -1});
  s->camera = std::make_unique<Camera>(cam, width, height);
  return s;
}

int add_material(RenderScene& s, MaterialDesc m, uint32_t set) {
  s.materials.push_back(make_material(m, set));
  return int(s.materials.size() - 1);
}

void set_material(RenderScene& s, uint32_t object, int material) {
  s.set_object_material(object, uint32_t(material));
  const Material& m = s.materials[size_t(material)];
  if (m.is_subsurface()) s.accel.set_probe_set(object, m.subsurface.set);
}

void add_mesh(RenderScene& s, TriangleMesh m, int material) {
  s.triangle_count += m.triangle_count();
  uint32_t id = s.accel.add(std::move(m));
  set_material(s, id, material);
}

void add_light(RenderScene& s, const LightDesc& l) {
  s.lights.emplace_back(l, nullptr);
  if (s.lights.back().is_infinite()) s.infinite_lights.push_back(int(s.lights.size() - 1));
  s.commit_lights();
}

DiffStats channel_difference(const Image& a, const Image& b, int channel, bool only_covered) {
  MeanVar mv;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (only_covered && (a.pixel(x, y)[3] < 1 || b.pixel(x, y)[3] < 1)) continue;
      mv.add(double(a.pixel(x, y)[channel]) - double(b.pixel(x, y)[channel]));
    }
  return {mv.mean, mv.std_error(), int(mv.n)};
}

}  // namespace dermis::test
