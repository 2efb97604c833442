#pragma once
/// The one description of a surface point that shading uses, built once per hit by the
/// integrator after the normals have been turned to the side the path arrived from
/// (after pbrt-v4's SurfaceInteraction: position, normals, UV derivatives and footprint).

#include <cstdint>

#include "shading/material/texture.h"
#include "src/core/vec.h"

namespace dermis {

struct ShadingPoint {
  Vec3 p;         ///< world position
  Vec3 p_offset;  ///< where rays leaving the point start (shadow-terminator offset, geometry/accel.h)
  /// p_offset lies off the triangle, on the smooth surface: rays leaving below the triangle's
  /// plane are then traced (visibility decides) instead of rejected as leaks.
  bool offset = false;
  Vec3 ng;              ///< unit geometric normal, on the side the path arrived from
  Vec3 ns;              ///< unit smooth shading normal (interpolated), on the same side as ng
  Vec3 dpdu;            ///< dp/du from the UVs (world units per UV unit); see has_uv_derivatives
  Vec3 dpdv;            ///< dp/dv from the UVs
  Vec2 uv;              ///< texture coordinates (barycentrics where the mesh has no UVs)
  Vec2 duvdx, duvdy;    ///< UV footprint of one pixel (the texture filter's width)
  uint32_t object = 0;  ///< object id: its material and subsurface set
  uint32_t prim = 0;    ///< triangle within the object
  /// +1 when the path arrived on the side the mesh's own orientation calls the outside,
  /// -1 otherwise (subsurface exits face out on the same side).
  float side = 1;
  float time = 0.5f;  ///< the ray's time in the frame's motion interval, [0, 1]
  /// False when the mesh has no UVs or they are degenerate on this triangle: dpdu and dpdv
  /// are then an orthonormal tangent frame, and bump mapping has no texture direction.
  bool has_uv_derivatives = false;
  /// The filter of this point's lookups: `coarse` past the camera's first hit and at probe
  /// hits (TextureFilter).
  TextureFilter filter = TextureFilter::fine;

  TextureContext texture() const { return {uv, duvdx, duvdy, filter}; }
};

}  // namespace dermis
