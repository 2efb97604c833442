#include "src/render/render_scene.h"

#include <algorithm>

#include "src/render/motion.h"
#include "src/render/representable.h"
#include "src/render/scene_cache.h"

namespace dermis {

bool shot_is_animated(const Shot& shot) {
  if (shot.camera.keys.size() > 1) return true;
  for (const ObjectDesc& o : shot.objects)
    if (o.keys.size() > 1 || o.mesh_sequence) return true;
  return false;
}

std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image,
                                                const std::vector<Material>& materials, SceneCache* cache) {
  auto rs = std::make_unique<RenderScene>();
  rs->settings = shot.render;
  FrameMotion fm = frame_motion(shot, frame);
  rs->camera = std::make_unique<Camera>(shot.camera, shot.render.width, shot.render.height, fm.interval, fm.blur);
  rs->materials = materials;
  rs->motion_vectors = std::find(shot.render.aovs.begin(), shot.render.aovs.end(), "motion") != shot.render.aovs.end();
  // Subsurface sets (numbered by make_materials): probes of a set hit the surfaces of every
  // object whose material belongs to it, so that a split asset blurs across its pieces.
  MeshCache local;
  MeshCache& meshes = cache ? cache->meshes() : local;
  meshes.start_build();
  for (const ObjectDesc& o : shot.objects) {
    uint32_t id = add_object(rs->accel, o, fm, meshes);
    rs->triangle_count += rs->accel.mesh(id).triangle_count();
    rs->set_object_material(id, uint32_t(o.material));
    const Material& m = rs->material(id);
    double reach = object_reach(rs->accel, id);
    check_object_reach(shot, o, reach);
    if (m.is_subsurface()) {
      check_probe_resolution(shot, o, shot.materials[size_t(o.material)], m, reach);
      rs->accel.set_probe_set(id, m.subsurface.set);
    }
  }
  rs->accel.commit();
  for (const LightDesc& l : shot.lights) {
    const Image* map = nullptr;
    if (l.type == LightType::Environment && !l.map.empty()) {
      rs->maps.push_back(std::make_unique<Image>(cache ? cache->image(l.map, load_image) : load_image(l.map)));
      map = rs->maps.back().get();
    }
    rs->lights.emplace_back(l, map);
    if (rs->lights.back().is_infinite()) rs->infinite_lights.push_back(int(rs->lights.size() - 1));
  }
  rs->commit_lights();
  return rs;
}

std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image,
                                                SceneCache* cache) {
  return build_render_scene(shot, frame, load_image, make_materials(shot.materials, {}), cache);
}

}  // namespace dermis
