#pragma once
/// Everything one frame needs to be rendered: geometry, materials, lights and camera,
/// built from a validated Shot.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geometry/accel.h"
#include "shading/bsdf/bsdf.h"
#include "src/core/image.h"
#include "src/render/camera.h"
#include "src/render/light_sampler.h"
#include "src/render/lights.h"
#include "src/render/subsurface.h"
#include "src/scene/shot.h"

namespace dermis {

/// Which strategies estimate direct light (tests compare them; renders use Mis).
enum class DirectStrategy { Mis, LightOnly, BsdfOnly };

struct RenderScene {
  RenderSettings settings;
  std::unique_ptr<Camera> camera;
  Accel accel;
  std::vector<MaterialDesc> materials;
  std::vector<int> mesh_material;  ///< material index per mesh id
  /// Per material index: the subsurface material, or empty for BSDF materials.
  std::vector<std::optional<SubsurfaceMaterial>> subsurface_materials;
  std::vector<Light> lights;
  std::vector<int> infinite_lights;  ///< indices of distant/environment lights
  /// Chooses the light of each next-event estimate (commit_lights() builds it).
  std::unique_ptr<LightSampler> light_sampler;
  size_t committed_lights = 0;  ///< lights.size() at the last commit_lights()
  /// Light-sample a constant environment even with other lights (benchmark comparisons).
  bool sample_constant_environment = false;
  std::vector<std::unique_ptr<Image>> maps;  ///< environment images owned here
  DirectStrategy strategy = DirectStrategy::Mis;
  bool motion_vectors = false;  ///< the "motion" AOV is requested
  size_t triangle_count = 0;

  /// After the lights are added (and accel.commit()): puts the area lights into the ray
  /// scene and builds the light sampler of settings.light_sampler (src/render/scene_lights.cpp).
  void commit_lights();
  /// The BSDF of a mesh's material at texture coordinates uv.
  Bsdf bsdf(int mesh, Vec2 uv = {}) const;
  /// The subsurface material of a mesh, or null.
  const SubsurfaceMaterial* subsurface(int mesh) const {
    int m = mesh_material[size_t(mesh)];
    return size_t(m) < subsurface_materials.size() && subsurface_materials[size_t(m)]
               ? &*subsurface_materials[size_t(m)]
               : nullptr;
  }
};

/// Loads the meshes (geometry/) and the environment maps (through `load_image`, so that
/// render/ does not depend on an image library), and builds the BVH.
/// Geometry and camera are those of `frame` (its shutter interval).
std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image);
/// True when some object or the camera is animated or a mesh sequence: each frame needs
/// its own build.
bool shot_is_animated(const Shot& shot);

}  // namespace dermis
