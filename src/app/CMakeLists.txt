add_library(dermis_app STATIC batch.cpp cli.cpp frame_list.cpp progress.cpp)
target_link_libraries(dermis_app PUBLIC dermis_core dermis_scene dermis_render dermis_io PRIVATE fmt::fmt CLI11::CLI11)
add_executable(dermis main.cpp)
target_link_libraries(dermis PRIVATE dermis_app)
