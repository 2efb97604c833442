# One test binary per module, linking only that module (and what it depends on): a test
# that needs a module it should not see fails to build.
function(dermis_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  set(name ${T_NAME})
  if(NOT name)  # positional form: dermis_add_test(name SOURCES ... LIBS ...)
    list(GET T_UNPARSED_ARGUMENTS 0 name)
  endif()
  add_executable(${name} ${T_SOURCES})
  # why -O1: test code spends its time in the modules it calls, which keep the build type's
  # optimization, while GoogleTest's macros make the test files the slowest to compile
  # (-O1 takes a quarter less time than -O3 on them; CI builds the suite twice on 2 cores).
  # Without -ffast-math and without FMA contraction (ISO C++20) the results do not depend on it.
  target_compile_options(${name} PRIVATE -O1)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main dermis_test_support)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "DERMIS_BIN=${CMAKE_BINARY_DIR}/bin;DERMIS_SOURCE=${CMAKE_SOURCE_DIR}")
endfunction()

add_subdirectory(support)
set(DERMIS_TEST_MODULES "core;geometry;subdiv;shading;bssrdf;scene;render;io;app" CACHE STRING "Modules whose tests are built")
foreach(m IN LISTS DERMIS_TEST_MODULES)
  add_subdirectory(${m})
endforeach()
# The fuzz targets' corpora, replayed (or, with DERMIS_FUZZ, the libFuzzer binaries).
add_subdirectory(fuzz)
