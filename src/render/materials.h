#pragma once
/// Builds the render-time materials (shading/material) from the shot's material
/// descriptions, once per shot: textures are opened through an injected loader (src/io's
/// OpenImageIO TextureSystem in the application), procedural ones made here, subsurface sets
/// numbered by name.

#include <functional>
#include <memory>
#include <vector>

#include "shading/material/material.h"
#include "src/scene/shot.h"

namespace dermis {

/// Opens an image texture. Throws dermis::Error naming `desc.location` (the JSON pointer)
/// for an unreadable file or an unknown colour space.
using TextureLoader = std::function<std::shared_ptr<const Texture>(const TextureDesc& desc)>;

/// The material of `desc` in subsurface set `set` (meaningful for subsurface materials).
/// Image textures need `load`; without one they are an Error naming the key.
Material make_material(const MaterialDesc& desc, uint32_t set = 0, const TextureLoader& load = {});

/// Every material of the shot, in order. Subsurface sets are numbered by name (sss_set,
/// default the material's name) in order of first appearance.
std::vector<Material> make_materials(const std::vector<MaterialDesc>& descs, const TextureLoader& load);

}  // namespace dermis
