dermis_add_test(NAME subdiv_test
  SOURCES test_cages.cpp cage_reader_test.cpp dicing_test.cpp tessellator_test.cpp errors_test.cpp embree_reference_test.cpp
          nonmanifold_test.cpp
  LIBS dermis_subdiv embree OpenSubdiv::osdCPU)
