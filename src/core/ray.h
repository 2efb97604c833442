#pragma once
/// A ray with the time that every segment of a path carries: geometry is intersected
/// where it is at that time. The time is a fraction of the frame's motion interval
/// (0 = its open, 1 = its close; render/camera.h's MotionInterval maps it to frames),
/// the same normalised time Embree's motion blur takes.

#include <limits>

#include "src/core/vec.h"

namespace dermis {

struct Ray {
  Vec3 o;
  Vec3 d;
  float tmin = 0;
  float tmax = std::numeric_limits<float>::infinity();
  float time = 0;  ///< shutter time in [0,1] of the frame's motion interval
};

/// Offset an origin off a surface along the geometric normal, scaled to the position's
/// magnitude: float error in a hit point grows with its distance from the origin.
inline Vec3 offset_ray_origin(Vec3 p, Vec3 ng, Vec3 w) {
  float mag = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z), 1.0f});
  float eps = 1e-4f * mag;
  return p + (dot(ng, w) < 0 ? -ng : ng) * eps;
}

}  // namespace dermis
