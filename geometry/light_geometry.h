#pragma once
// Internal to geometry/: the Embree geometry of area lights in the main scene. Quads are
// Embree quads with a filter that lets rays through the back of one-sided quads; spheres
// are a user geometry intersected analytically (the near root only: a sphere emits
// outward, and a ray from inside passes through). Both carry the light ray-mask bit only,
// so that queries for surfaces alone skip them.
#include <embree3/rtcore.h>

#include <vector>

#include "geometry/accel.h"

namespace dermis {

/// Ray masks: surfaces keep Embree's default geometry mask (all bits); lights have only
/// kLightMask, which rays for surfaces alone leave out.
inline constexpr unsigned kSurfaceRayMask = 1u;
inline constexpr unsigned kLightMask = 2u;

/// The intersect context of every main-scene query: Embree's (first, so that Embree's
/// pointer to it is also one to this) and an area light that does not occlude the ray.
struct LightRayContext {
  RTCIntersectContext ctx;
  int skip_light = -1;
};

struct LightGeometry {
  struct Quad {
    Vec3 n;  // unit normal, cross(edge_u, edge_v)
    bool two_sided;
    int light;
  };
  struct Sphere {
    Vec3 c;
    float r;
    int light;
  };
  std::vector<Quad> quads;
  std::vector<Sphere> spheres;
  RTCGeometry quad_geom = nullptr, sphere_geom = nullptr;
  unsigned quad_id = RTC_INVALID_GEOMETRY_ID, sphere_id = RTC_INVALID_GEOMETRY_ID;
};

/// Attach the shapes' geometry to `scene` (replacing what `g` held); the caller commits.
void attach_light_geometry(RTCScene scene, const std::vector<LightShape>& shapes, LightGeometry& g);
/// Detach and release what `g` holds.
void detach_light_geometry(RTCScene scene, LightGeometry& g);
/// The light index of a hit on geometry `geom_id`, primitive `prim`, or -1 for a surface.
int light_of_hit(const LightGeometry& g, unsigned geom_id, unsigned prim);

}  // namespace dermis
