#include "src/render/representable.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "src/core/error.h"
#include "src/scene/limits.h"

namespace dermis {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double max_norm(const std::vector<Vec3>& points) {
  double m = 0;
  for (const Vec3& p : points) {
    double n = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    if (!(n <= m)) m = n;  // why: NaN wins, so that a non-finite mesh is reported too
  }
  return m;
}

}  // namespace

double object_reach(const Accel& accel, uint32_t id) {
  const TriangleMesh& mesh = accel.mesh(id);
  double r = 0;
  for (size_t k = 0; k < mesh.time_steps(); ++k) r = std::max(r, max_norm(mesh.step_positions(k)));
  const std::vector<Trs>& steps = accel.instance_steps(id);
  if (steps.empty()) return r;
  double reach = 0;
  for (const Trs& s : steps) {
    double t = std::sqrt(double(s.translate.x) * s.translate.x + double(s.translate.y) * s.translate.y +
                         double(s.translate.z) * s.translate.z);
    double sc = std::max({std::abs(double(s.scale.x)), std::abs(double(s.scale.y)), std::abs(double(s.scale.z))});
    reach = std::max(reach, t + sc * r);
  }
  return reach;
}

void check_object_reach(const Shot& shot, const ObjectDesc& o, double reach) {
  if (reach <= limits::kMaxCoordinate * (1 + 1e-6)) return;  // why the slack: float rounding of a mesh at the limit
  std::string where = o.location + (!o.keys.empty() ? "/animation" : "/transform");
  bool moved = !o.keys.empty() || !(o.object_to_world.m == Mat4::identity());
  if (!moved) where = o.location + "/mesh";
  throw Error(shot.path, where,
              "object '" + o.name + "' reaches " + number(reach) + " from the origin in world space, beyond the " +
                  number(limits::kMaxCoordinate) + " Dermis traces" +
                  (moved ? " (check the transform's scale and translation, and the mesh's units)"
                         : " (check the mesh's units)"));
}

void check_probe_resolution(const Shot& shot, const ObjectDesc& o, const MaterialDesc& desc, const Material& m,
                            double reach) {
  if (!m.is_subsurface() || !m.subsurface.scale.is_constant()) return;
  RgbProfile profile = m.profile_at(TextureContext{}, m.albedo.value);
  double shortest = std::numeric_limits<double>::infinity();
  int channel = -1;
  for (int c = 0; c < 3; ++c) {
    if (!profile.active(c)) continue;
    for (const WeightedLobe& l : profile.channels[size_t(c)].lobes)
      if (l.lobe.rmax() < shortest) shortest = l.lobe.rmax(), channel = c;
  }
  if (channel < 0) return;
  // why 2^-23: the spacing of floats just below `reach` (the unit roundoff of a position).
  double step = std::max(reach, 1e-30) * std::ldexp(1.0, -23);
  if (shortest >= kMinProbeUlps * step) return;
  throw Error(shot.path, desc.location,
              "material '" + desc.name + "': its subsurface profile reaches only " + number(shortest) + " in channel " +
                  "RGB"[channel] + ", too short for single-precision probes on object '" + o.name +
                  "', which lies up to " + number(reach) + " from the origin (positions there are resolved to " +
                  number(step) + "; the profile needs at least " + number(kMinProbeUlps * step) +
                  "): use a larger radius or scale, move the object nearer the origin, or a diffuse material");
}

}  // namespace dermis
