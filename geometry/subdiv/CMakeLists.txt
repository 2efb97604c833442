# Subdivision cages tessellated with OpenSubdiv. OpenSubdiv and Embree are
# PRIVATE: no public header of this library includes them.
add_library(dermis_subdiv STATIC cage_reader.cpp cage_topology.cpp dicing.cpp osd_limit.cpp subdiv_settings.cpp
                                 tessellator.cpp)
target_link_libraries(dermis_subdiv PUBLIC dermis_core dermis_geometry PRIVATE OpenSubdiv::osdCPU embree)
