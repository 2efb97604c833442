dermis_add_test(NAME app_test SOURCES batch_test.cpp cli_test.cpp cli_parse_test.cpp reuse_test.cpp subdiv_cli_test.cpp
  LIBS dermis_app nlohmann_json::nlohmann_json)
# The CLI under test must be built before the tests run.
add_dependencies(app_test dermis)
dermis_add_test(NAME feature_matrix_test SOURCES feature_matrix_test.cpp LIBS dermis_app nlohmann_json::nlohmann_json)
add_dependencies(feature_matrix_test dermis)
# `dermis seams` end to end (scenes written by the test, textures through OIIO) and the
# seam finder of src/tools.
dermis_add_test(NAME seams_test SOURCES seams_test.cpp LIBS dermis_tools OpenImageIO::OpenImageIO)
add_dependencies(seams_test dermis)
dermis_add_test(NAME texture_cli_test SOURCES texture_cli_test.cpp LIBS dermis_io OpenImageIO::OpenImageIO)
add_dependencies(texture_cli_test dermis)
# `dermis farm` on a local single-node Slurm cluster (tests/farm/slurm_cluster.sh).
dermis_add_test(NAME farm_test SOURCES ${CMAKE_SOURCE_DIR}/tests/farm/farm_test.cpp LIBS dermis_app)
add_dependencies(farm_test dermis)
