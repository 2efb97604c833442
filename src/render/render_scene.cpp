#include "src/render/render_scene.h"

#include <algorithm>
#include <map>

#include "src/render/motion.h"

namespace dermis {

Bsdf RenderScene::bsdf(int mesh, Vec2 uv) const {
  const MaterialDesc& m = materials[mesh_material[mesh]];
  Rgb albedo = m.albedo_checker ? m.albedo_checker->at(uv) : m.albedo;
  if (m.type == MaterialType::CoatedDiffuse) return Bsdf::coated_diffuse(albedo, m.roughness, m.ior);
  return Bsdf::diffuse(albedo);
}

bool shot_is_animated(const Shot& shot) {
  if (shot.camera.keys.size() > 1) return true;
  for (const ObjectDesc& o : shot.objects)
    if (o.keys.size() > 1 || o.mesh_sequence) return true;
  return false;
}

std::unique_ptr<RenderScene> build_render_scene(const Shot& shot, int frame,
                                                const std::function<Image(const std::string&)>& load_image) {
  auto rs = std::make_unique<RenderScene>();
  rs->settings = shot.render;
  FrameMotion fm = frame_motion(shot, frame);
  rs->camera = std::make_unique<Camera>(shot.camera, shot.render.width, shot.render.height, fm.interval, fm.blur);
  rs->materials = shot.materials;
  rs->motion_vectors = std::find(shot.render.aovs.begin(), shot.render.aovs.end(), "motion") != shot.render.aovs.end();
  // Subsurface sets by name (default: the material's own name): probes of a set hit the
  // surfaces of every object whose material belongs to it, so that a split asset blurs
  // across its pieces.
  std::map<std::string, uint32_t> sets;
  rs->subsurface_materials.resize(shot.materials.size());
  for (size_t i = 0; i < shot.materials.size(); ++i) {
    const MaterialDesc& m = shot.materials[i];
    if (m.type != MaterialType::Subsurface) continue;
    std::string name = m.subsurface.set.empty() ? m.name : m.subsurface.set;
    uint32_t id = sets.emplace(name, uint32_t(sets.size())).first->second;
    rs->subsurface_materials[i] = SubsurfaceMaterial::from_desc(m, id);
  }
  MeshCache cache;
  for (const ObjectDesc& o : shot.objects) {
    uint32_t id = add_object(rs->accel, o, fm, cache);
    rs->triangle_count += rs->accel.mesh(id).triangle_count();
    rs->mesh_material.push_back(o.material);
    if (const SubsurfaceMaterial* sm = rs->subsurface(int(id))) rs->accel.set_probe_set(id, sm->set);
  }
  rs->accel.commit();
  for (const LightDesc& l : shot.lights) {
    const Image* map = nullptr;
    if (l.type == LightType::Environment && !l.map.empty()) {
      rs->maps.push_back(std::make_unique<Image>(load_image(l.map)));
      map = rs->maps.back().get();
    }
    rs->lights.emplace_back(l, map);
    if (rs->lights.back().is_infinite()) rs->infinite_lights.push_back(int(rs->lights.size() - 1));
  }
  rs->commit_lights();
  return rs;
}

}  // namespace dermis
