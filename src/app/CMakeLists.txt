add_library(dermis_app STATIC batch.cpp progress.cpp seams.cpp)
target_link_libraries(dermis_app PUBLIC dermis_core dermis_scene dermis_render dermis_io dermis_tools PRIVATE fmt::fmt)
add_executable(dermis main.cpp)
target_link_libraries(dermis PRIVATE dermis_app CLI11::CLI11)
