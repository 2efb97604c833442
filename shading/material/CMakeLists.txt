# shading/material: runtime materials and the texture interface (no OIIO: image textures are
# injected from src/io).
add_library(dermis_material STATIC material.cpp)
target_link_libraries(dermis_material PUBLIC dermis_shading dermis_bssrdf)
