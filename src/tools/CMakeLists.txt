# src/tools: analyses of rendered shots for the command-line tools (seams between meshes).
add_library(dermis_tools STATIC seams.cpp)
target_link_libraries(dermis_tools PUBLIC dermis_core dermis_render)
