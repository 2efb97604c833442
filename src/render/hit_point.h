#pragma once
/// Shading points of ray hits: the surface at the ray's time (geometry/), its normals turned
/// to the side the path arrived from, the UV derivatives, and the pixel footprint for texture
/// filtering.
///
/// Footprint: a ray cone (T. Akenine-Möller et al., "Texture Level of Detail Strategies for
/// Real-Time Ray Tracing", Ray Tracing Gems, 2019, ch. 20; also pbrt-v4's approximate
/// dp/dx, dp/dy): a cone of `cone_width` (scene units across) meets the surface in an
/// ellipse stretched by 1 / cos theta along the incoming direction's projection; its two
/// axes, expressed in the UV parametrisation by least squares, are duvdx and duvdy.

#include "geometry/accel.h"
#include "shading/material/shading_point.h"

namespace dermis {

struct RenderScene;

/// The shading point where `ray` hit, with a cone of width `cone_width` there.
ShadingPoint make_shading_point(const RenderScene& s, const Hit& hit, const Ray& ray, float cone_width);

/// The shading point of a subsurface probe hit. Its normals face out on side `side` of the
/// mesh's orientation (+1: where its normals point), the side the path entered the material
/// from; its footprint is the shading point's cone width `cone_width`, isotropic, and its
/// lookups filter coarsely (TextureFilter::coarse).
ShadingPoint make_probe_point(const RenderScene& s, const Hit& hit, const Ray& probe, float side, float cone_width);

}  // namespace dermis
