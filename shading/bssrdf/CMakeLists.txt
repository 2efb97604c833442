# shading/bssrdf: BSSRDF profiles, probe sampling and hit weights (no rays, no scenes).
add_library(dermis_bssrdf STATIC
  fresnel_boundary.cpp
  probe.cpp
  reference.cpp
  profile.cpp)
target_link_libraries(dermis_bssrdf PUBLIC dermis_core)
