dermis_add_test(NAME bssrdf_test
  SOURCES profile_test.cpp probe_test.cpp fresnel_boundary_test.cpp reference_test.cpp
  LIBS dermis_bssrdf)
