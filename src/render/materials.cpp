#include "src/render/materials.h"

#include <map>

#include "src/core/error.h"

namespace dermis {

namespace {

std::shared_ptr<const Texture> open_texture(const TextureDesc& t, const TextureLoader& load) {
  if (t.kind == TextureDesc::Kind::Checker)
    return std::make_shared<CheckerTexture>(t.checker.scale, t.checker.a, t.checker.b);
  if (!load) throw Error("", t.location, "image textures need a texture system (none was given)");
  return load(t);
}

RgbInput rgb_input(const Param<Rgb>& p, const TextureLoader& load) {
  RgbInput in{p.value, {}};
  if (p.texture) in.texture = open_texture(*p.texture, load);
  return in;
}

FloatInput float_input(const Param<float>& p, const TextureLoader& load) {
  FloatInput in{p.value, {}};
  if (p.texture) in.texture = open_texture(*p.texture, load);
  return in;
}

}  // namespace

Material make_material(const MaterialDesc& d, uint32_t set, const TextureLoader& load) {
  Material m;
  m.name = d.name;
  m.kind = d.type == MaterialType::Subsurface      ? MaterialKind::subsurface
           : d.type == MaterialType::CoatedDiffuse ? MaterialKind::coated_diffuse
                                                   : MaterialKind::diffuse;
  m.albedo = rgb_input(d.albedo, load);
  m.roughness = float_input(d.roughness, load);
  m.ior = d.ior;
  if (d.bump) m.bump.texture = open_texture(*d.bump, load);
  m.bump_scale = d.bump_scale;
  if (m.kind == MaterialKind::subsurface) {
    const SubsurfaceDesc& s = d.subsurface;
    SubsurfaceParams& p = m.subsurface;
    for (const ProfileLobeDesc& l : s.lobes) p.profile.lobes.push_back({l.kind, l.weight, l.radius});
    p.scale = float_input(s.scale, load);
    p.boundary =
        s.boundary == BoundaryKind::lambert ? SubsurfaceBoundary::lambert() : SubsurfaceBoundary::fresnel(d.ior);
    p.options = s.options;
    p.coat = s.coat;
    p.coat_roughness = float_input(s.coat_roughness, load);
    p.diffuse_depth = s.diffuse_depth;
    p.albedo_blur = s.albedo_blur;
    p.set = set;
    p.estimator = s.estimator;
    p.reference_samples = s.reference_samples;
  }
  m.finalize();
  return m;
}

std::vector<Material> make_materials(const std::vector<MaterialDesc>& descs, const TextureLoader& load) {
  std::map<std::string, uint32_t> sets;
  std::vector<Material> out;
  out.reserve(descs.size());
  for (const MaterialDesc& d : descs) {
    uint32_t set = 0;
    if (d.type == MaterialType::Subsurface) {
      std::string name = d.subsurface.set.empty() ? d.name : d.subsurface.set;
      set = sets.emplace(name, uint32_t(sets.size())).first->second;
    }
    out.push_back(make_material(d, set, load));
  }
  return out;
}

}  // namespace dermis
