# Third-party packages (Debian 12). Three of their CMake configs need repairs:
# OpenSubdiv's config names a static libosdCPU.a that Debian does not ship (FindOpenSubdiv.cmake
# here finds the headers and libosdCPU.so instead); OpenImageIO's imported target lists
# /usr/include/opencv4, which does not exist; OpenColorIO's config lives flat in /usr/share/cmake
# and computes its include directory as /include. The last two are repaired below.

# Remove include directories that do not exist from an imported target (Debian's OIIO
# config lists /usr/include/opencv4; OCIO's computes /include).
function(dermis_drop_missing_includes target)
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT dirs)
    return()
  endif()
  set(kept "")
  foreach(d IN LISTS dirs)
    if(EXISTS "${d}" AND NOT d STREQUAL "/include")
      list(APPEND kept "${d}")
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
endfunction()

find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(embree 3.13 CONFIG REQUIRED)
find_package(OpenSubdiv REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
dermis_drop_missing_includes(OpenImageIO::OpenImageIO)
dermis_drop_missing_includes(OpenImageIO::OpenImageIO_Util)
find_package(OpenColorIO CONFIG REQUIRED HINTS /usr/share/cmake)
dermis_drop_missing_includes(OpenColorIO::OpenColorIO)
find_package(fmt CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
if(DERMIS_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
