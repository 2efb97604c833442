# Shot loader: good shots parse to their values, every error path names file + pointer.
dermis_add_test(NAME scene_test SOURCES shot_loader_test.cpp shot_errors_test.cpp frame_path_test.cpp motion_keys_test.cpp subsurface_keys_test.cpp limits_test.cpp
                     subdiv_keys_test.cpp light_sampler_key_test.cpp
                LIBS dermis_scene)
# why: an absolute path, so that the binary also runs from the build directory.
target_compile_definitions(scene_test PRIVATE DERMIS_TEST_SCENES="${DERMIS_ROOT}/tests/scenes")

# Every example and every good test shot validates against docs/shot.schema.json, and the
# schema rejects the bad shots it can see (Debian's python3-jsonschema).
find_program(DERMIS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(DERMIS_PYTHON3 NAMES python3)
add_test(NAME scene_schema_validates_shots
         COMMAND ${DERMIS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/validate_schema.py --root ${DERMIS_ROOT})

# The bad-input matrix through `dermis render` (tests/scenes/bad/EXPECTED.tsv).
dermis_add_test(NAME bad_input_test SOURCES bad_input_test.cpp LIBS dermis_core)
target_compile_definitions(bad_input_test PRIVATE DERMIS_TEST_SCENES="${DERMIS_ROOT}/tests/scenes")
add_dependencies(bad_input_test dermis)
