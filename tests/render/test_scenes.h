#pragma once
// Small scenes built in code for the render tests.
#include <memory>

#include "src/render/render_scene.h"

namespace dermis::test {

/// Icosphere of `radius` (faceted: no shading normals, so it is exactly convex).
TriangleMesh icosphere(float radius, int subdivisions);
/// A square in the plane y = 0 spanning [-s, s] in x and z, facing +y.
TriangleMesh floor_square(float s);

/// A scene with the camera on +z looking at the origin, no meshes, no lights.
std::unique_ptr<RenderScene> empty_scene(int width, int height, int spp, float fov = 30, Vec3 eye = {0, 0, 5});

/// Material index of a new material appended to the scene (in subsurface set `set`).
int add_material(RenderScene& s, MaterialDesc m, uint32_t set = 0);
/// Gives object `object` (already added to s.accel) material `material`, and puts it in the
/// material's subsurface set.
void set_material(RenderScene& s, uint32_t object, int material);
void add_mesh(RenderScene& s, TriangleMesh m, int material);
void add_light(RenderScene& s, const LightDesc& l);

/// Differences of two renders per pixel: their mean and its standard error, from the
/// spread of the differences themselves (pixels are independent estimates).
struct DiffStats {
  double mean = 0, std_error = 0;
  int n = 0;
};
DiffStats channel_difference(const Image& a, const Image& b, int channel, bool only_covered);

}  // namespace dermis::test
