// RenderScene::commit_lights: area lights into the ray scene, and the light sampler.
#include <cmath>

#include "src/render/render_scene.h"

namespace dermis {

void RenderScene::commit_lights() {
  std::vector<LightShape> shapes;
  Vec3 lo, hi;
  accel.bounds(lo, hi);
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights[i];
    if (!l.is_area()) continue;
    LightShape s;
    s.light = int(i);
    if (l.type() == LightType::Quad) {
      s.kind = LightShape::Kind::Quad;
      s.corner = l.corner();
      s.edge_u = l.edge_u();
      s.edge_v = l.edge_v();
      s.two_sided = l.two_sided();
    } else {
      s.kind = LightShape::Kind::Sphere;
      s.center = l.center();
      s.radius = l.radius();
    }
    shapes.push_back(s);
    LightBounds b = l.bounds();
    lo = vmin(lo, b.lo);
    hi = vmax(hi, b.hi);
  }
  accel.set_lights(shapes);
  // The radius of the scene's bounding sphere weighs lights at infinity for the power
  // sampler (1 for an empty scene).
  float radius = lo.x <= hi.x ? 0.5f * length(hi - lo) : 0.0f;
  if (!(radius > 0) || !std::isfinite(radius)) radius = 1;
  light_sampler = make_light_sampler(settings.light_sampler, lights, radius, sample_constant_environment);
  committed_lights = lights.size();
}

}  // namespace dermis
