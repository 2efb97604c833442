dermis_add_test(NAME app_test SOURCES cli_test.cpp subdiv_cli_test.cpp LIBS dermis_app)
# The CLI under test must be built before the tests run.
add_dependencies(app_test dermis)
dermis_add_test(NAME feature_matrix_test SOURCES feature_matrix_test.cpp LIBS dermis_app nlohmann_json::nlohmann_json)
add_dependencies(feature_matrix_test dermis)
