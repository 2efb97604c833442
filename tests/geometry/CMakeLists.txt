dermis_add_test(NAME geometry_test SOURCES obj_file_test.cpp obj_reader_test.cpp accel_test.cpp light_geometry_test.cpp probe_motion_test.cpp set_triangles_test.cpp
                LIBS dermis_geometry)
