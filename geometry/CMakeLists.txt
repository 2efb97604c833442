add_library(dermis_geometry STATIC accel.cpp embree_device.cpp light_geometry.cpp obj_file.cpp obj_reader.cpp)
target_link_libraries(dermis_geometry PUBLIC dermis_core PRIVATE embree)
