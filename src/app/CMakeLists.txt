add_library(dermis_app STATIC batch.cpp cli.cpp frame_files.cpp frame_list.cpp preflight.cpp progress.cpp
  farm.cpp seams.cpp sheet_command.cpp signals.cpp)
target_link_libraries(dermis_app PUBLIC dermis_core dermis_scene dermis_render dermis_io dermis_tools
  PRIVATE fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(dermis main.cpp)
target_link_libraries(dermis PRIVATE dermis_app)
