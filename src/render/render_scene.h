#pragma once
/// Everything one frame needs to be rendered: geometry, materials, lights and camera,
/// built from a validated Shot.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geometry/accel.h"
#include "shading/material/material.h"
#include "src/core/image.h"
#include "src/render/camera.h"
#include "src/render/light_sampler.h"
#include "src/render/lights.h"
#include "src/render/materials.h"
#include "src/scene/shot.h"

namespace dermis {

/// Which strategies estimate direct light (tests compare them; renders use Mis).
enum class DirectStrategy { Mis, LightOnly, BsdfOnly };

struct RenderScene {
  RenderSettings settings;
  std::unique_ptr<Camera> camera;
  Accel accel;
  std::vector<Material> materials;        ///< built once per shot (make_materials)
  std::vector<uint32_t> object_material;  ///< material index per object id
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
  /// Rays leave shading points from the shadow-terminator offset (geometry/accel.h); tests
  /// turn it off to show what it corrects.
  bool terminator_offset = true;
  size_t triangle_count = 0;

  /// After the lights are added (and accel.commit()): puts the area lights into the ray
  /// scene and builds the light sampler of settings.light_sampler (src/render/scene_lights.cpp).
  void commit_lights();
  /// The material of an object.
  const Material& material(uint32_t object) const { return materials[object_material[object]]; }
  /// Adds an object's material (tests and tools that build scenes in code): the objects
  /// added to `accel` so far get materials in order.
  void set_object_material(uint32_t object, uint32_t material) {
    if (object_material.size() <= object) object_material.resize(size_t(object) + 1, 0);
    object_material[object] = material;
  }
};

class SceneCache;

/// Loads the meshes (geometry/) and the environment maps (through `load_image`, so that
/// render/ does not depend on an image library), and builds the BVH. `materials` are the
/// shot's, built once (make_materials). Geometry and camera are those of `frame` (its
/// shutter interval). With a `cache` shared by the frames of a shot, what did not change
/// since an earlier frame is reused (src/render/scene_cache.h); the result is the same as
/// without it.
std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image,
                                                const std::vector<Material>& materials, SceneCache* cache = nullptr);
/// As above with the shot's materials built here without an image texture system (image
/// textures are then an Error; tests and benchmarks of untextured shots).
std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image,
                                                SceneCache* cache = nullptr);
/// True when some object or the camera is animated or a mesh sequence: each frame needs
/// its own build.
bool shot_is_animated(const Shot& shot);

}  // namespace dermis
