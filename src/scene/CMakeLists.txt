# Shot file v1 (docs/scene-format.md): JSON -> validated Shot description. nlohmann-json
# stays private: no public header of this module includes it. shot.h holds the plain
# SubdivSettings of geometry/subdiv (no OpenSubdiv in that header); the loader spells its
# enums with geometry/subdiv's to_string.
add_library(dermis_scene STATIC shot_loader.cpp json_reader.cpp frame_path.cpp)
target_link_libraries(dermis_scene PUBLIC dermis_core dermis_subdiv dermis_bssrdf PRIVATE nlohmann_json::nlohmann_json)
