#pragma once
/// Perspective camera with a thin lens, a shutter interval with a shutter curve, and a
/// keyframed camera-to-world evaluated at each ray's exact time (camera blur).

#include "src/core/animation.h"
#include "src/core/ray.h"
#include "src/core/transform.h"
#include "src/scene/shot.h"

namespace dermis {

/// The motion interval of one frame, in frames: ray time t in [0,1] maps to
/// open + t (close - open). Zero length when nothing is blurred.
struct MotionInterval {
  float open = 0, close = 0;
  float at(float t) const { return open + t * (close - open); }
  float length() const { return close - open; }
};

class Camera {
 public:
  /// `interval`: the frame's motion interval (absolute frames); `blur`: whether rays
  /// spread over the shutter (else every ray is at the interval's centre).
  Camera(const CameraDesc& desc, int width, int height, MotionInterval interval = {}, bool blur = false);
  /// Ray through film position (x, y) in pixels (origin top-left, y down), lens sample
  /// `u_lens` in [0,1)^2, and shutter sample `u_time` in [0,1) (warped by the curve).
  Ray generate_ray(Vec2 film, Vec2 u_lens, float u_time) const;
  /// World to camera space (camera looks down -z, +y up) at ray time t.
  Mat4 world_to_camera(float t = 0.5f) const { return camera_to_world(t).inv; }
  /// World to normalised device coordinates: x, y in [0,1] across the image (y down),
  /// z the perspective depth in [0,1] between near 0.01 and far 1e5.
  Mat4 world_to_ndc(float t = 0.5f) const;
  Transform camera_to_world(float t = 0.5f) const;
  /// Depth along the view axis of a world point (positive in front), at ray time t.
  float depth(Vec3 p, float t = 0.5f) const;
  /// Raster position (pixels, y down) of a world point at ray time t; false if behind.
  bool project(Vec3 p, float t, Vec2& raster) const;
  /// Angle (radians) one pixel subtends at the image centre: the spread of a pixel's ray
  /// cone per unit distance.
  float pixel_spread() const { return 2 * tan_half_fov_ / float(height_); }
  bool blurs() const { return blur_; }
  bool has_lens() const { return lens_radius_ > 0; }
  bool is_animated() const { return animated_; }
  const MotionInterval& interval() const { return interval_; }

 private:
  Transform static_c2w_;
  AnimatedTransform anim_;
  bool animated_ = false;
  float tan_half_fov_, aspect_;
  int width_, height_;
  float lens_radius_, focus_distance_;
  MotionInterval interval_;
  bool blur_;
  CameraDesc::Curve curve_;
};

}  // namespace dermis
