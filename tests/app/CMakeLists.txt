dermis_add_test(NAME app_test SOURCES cli_test.cpp cli_parse_test.cpp subdiv_cli_test.cpp LIBS dermis_app)
# The CLI under test must be built before the tests run.
add_dependencies(app_test dermis)
