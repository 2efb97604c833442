#pragma once
/// Unidirectional path tracer: next-event estimation and BSDF sampling combined by
/// multiple importance sampling (power heuristic; Veach 1997, ch. 9), Russian roulette
/// after rr_depth bounces, at most max_depth bounces.

#include <cstdint>

#include "src/core/sampler.h"
#include "src/render/render_scene.h"
#include "src/render/sampler_dims.h"

namespace dermis {

/// What one camera sample returns: the radiance and the first-hit AOVs.
struct PathResult {
  Rgb L;
  float alpha = 0;    ///< 1 if the camera ray hit a surface or an area light
  Rgb albedo;         ///< first-hit albedo (a subsurface material's at the shading point)
  Vec3 N;             ///< first-hit world shading normal (bumped; facing the camera)
  float Z = 0;        ///< first-hit depth along the view axis (infinity on a miss)
  Vec2 motion;        ///< first-hit screen motion in pixels per frame (+x right, +y up)
  Rgb sss;            ///< the part of L whose first scattering event was subsurface
  uint64_t rays = 0;  ///< rays traced (closest-hit and shadow), for the ray-rate figure
};

/// Width (scene units) of the texture footprint per unit of distance along a path: the
/// camera's angle per pixel, narrowed for many samples per pixel (the pixel filter then
/// integrates the texture: pbrt-v4 scales its differentials by max(1/8, 1/sqrt(spp))).
float footprint_spread(const RenderScene& scene);

PathResult trace_path(const RenderScene& scene, const Ray& camera_ray, Sampler& sampler);

}  // namespace dermis
