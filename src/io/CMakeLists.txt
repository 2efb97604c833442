# src/io: image files (OpenImageIO) and colour management (OpenColorIO). Both libraries
# stay PRIVATE: their headers (and OIIO's bundled fmt) never reach other modules.
add_library(dermis_io STATIC atomic_file.cpp color.cpp contact_sheet.cpp exr_output.cpp frame_check.cpp image_input.cpp
            oiio_write.cpp texture_cache.cpp texture_system.cpp texture_tiles.cpp)
# color.h takes the shot's ColorDesc (src/scene/shot.h).
target_link_libraries(dermis_io
  PUBLIC dermis_core dermis_scene
  PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util OpenColorIO::OpenColorIO)
# why: the bundled config is found without installing (source tree) and after `install`
# (<prefix>/share/dermis/ocio, looked up relative to the executable).
target_compile_definitions(dermis_io PRIVATE
  DERMIS_OCIO_SOURCE_CONFIG="${CMAKE_SOURCE_DIR}/ocio/config.ocio"
  DERMIS_OCIO_INSTALL_SUBDIR="share/dermis/ocio")
install(FILES ${CMAKE_SOURCE_DIR}/ocio/config.ocio DESTINATION share/dermis/ocio)
