# The tests read files back with OpenImageIO and check the config with OpenColorIO
# directly: an independent path from the one under test.
dermis_add_test(io_test
  SOURCES exr_output_test.cpp image_input_test.cpp color_test.cpp atomic_file_test.cpp texture_system_test.cpp contact_sheet_test.cpp
  LIBS dermis_io OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util OpenColorIO::OpenColorIO
       OpenEXR::OpenEXR Imath::Imath)
