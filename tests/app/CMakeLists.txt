dermis_add_test(NAME app_test SOURCES batch_test.cpp cli_test.cpp cli_parse_test.cpp reuse_test.cpp subdiv_cli_test.cpp
  LIBS dermis_app nlohmann_json::nlohmann_json)
# The CLI under test must be built before the tests run.
add_dependencies(app_test dermis)
dermis_add_test(NAME feature_matrix_test SOURCES feature_matrix_test.cpp LIBS dermis_app nlohmann_json::nlohmann_json)
add_dependencies(feature_matrix_test dermis)
# `dermis farm` on a local single-node Slurm cluster (tests/farm/slurm_cluster.sh).
dermis_add_test(NAME farm_test SOURCES ${CMAKE_SOURCE_DIR}/tests/farm/farm_test.cpp LIBS dermis_app)
add_dependencies(farm_test dermis)
