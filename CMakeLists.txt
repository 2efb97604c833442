cmake_minimum_required(VERSION 3.25)
project(Dermis VERSION 0.1.0 LANGUAGES CXX)

option(DERMIS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DERMIS_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(DERMIS_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
option(DERMIS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)

add_compile_options(-Wall -Wextra)
# why -fno-math-errno: nothing reads errno after a math call, and without it every std::sqrt
# (and lrint, and the like) is followed by a NaN check and a branch to the library call that
# would set errno; the results are the same bits either way.
add_compile_options(-fno-math-errno)
if(DERMIS_SANITIZE)
  # why -fno-sanitize=vptr: the dynamic-type check of every member call and cast through a
  # polymorphic pointer costs a seventh of the instrumented build's compile time, and the
  # renderer's few class hierarchies (textures, exceptions) are cast down only by
  # dynamic_cast, which checks the type itself; the rest of -fsanitize=undefined stays.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

include(DermisDeps)

# Every module includes from the repository root: #include "shading/bsdf/lambert.h".
set(DERMIS_ROOT ${CMAKE_SOURCE_DIR})
configure_file(src/core/version.h.in ${CMAKE_BINARY_DIR}/generated/src/core/version.h @ONLY)

# Module libraries; the dependency direction is enforced by what each one links.
add_subdirectory(src/core)
add_subdirectory(geometry)
add_subdirectory(geometry/subdiv)
add_subdirectory(shading)
add_subdirectory(shading/bssrdf)
add_subdirectory(shading/material)
add_subdirectory(src/scene)
add_subdirectory(src/render)
add_subdirectory(src/tools)
add_subdirectory(src/io)
add_subdirectory(src/app)
if(DERMIS_SANITIZE)
  # why: the sanitizer build exists to run the test suite, where these modules (shot
  # parsing, the CLI and farm commands, file I/O, the seam analysis) take little of the run
  # time but, instrumented at -O2, most of the build time (shot_loader.cpp alone ~45 s);
  # at -O1 they build about 30 % faster. The rendering modules keep the build type's -O2.
  foreach(target dermis_scene dermis_app dermis_io dermis_tools)
    target_compile_options(${target} PRIVATE -O1)
  endforeach()
endif()

if(DERMIS_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
elseif(DERMIS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(DERMIS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
