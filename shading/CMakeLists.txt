# shading: BSDFs (and later BSSRDF profiles, materials, the texture interface). Depends on
# src/core only: no Embree, no OIIO, no geometry.
add_library(dermis_shading STATIC
  bsdf/bsdf.cpp
  bsdf/coat_table.cpp
  bsdf/coated_diffuse.cpp
  bsdf/dielectric_coat.cpp
  bsdf/fresnel.cpp
  bsdf/lambert.cpp
  bsdf/microfacet.cpp)
target_link_libraries(dermis_shading PUBLIC dermis_core)
