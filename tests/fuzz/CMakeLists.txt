# Fuzz targets (libFuzzer entry points LLVMFuzzerTestOneInput) with seed corpora under
# corpus/<target>/. With DERMIS_FUZZ (clang, ./scripts/fuzz) each links libFuzzer and is
# run by the script; otherwise each links replay_main.cpp and the suite replays its corpus,
# so that every past finding stays a regression test.
set(DERMIS_FUZZ_TARGETS shot obj cli)
set(DERMIS_FUZZ_LIBS_shot dermis_scene)
set(DERMIS_FUZZ_LIBS_obj dermis_geometry dermis_subdiv)
set(DERMIS_FUZZ_LIBS_cli dermis_app)
foreach(t IN LISTS DERMIS_FUZZ_TARGETS)
  if(DERMIS_FUZZ)
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${t}_replay)
    add_executable(${exe} fuzz_${t}.cpp replay_main.cpp)
    add_test(NAME fuzz_${t}_replays_corpus COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  endif()
  target_link_libraries(${exe} PRIVATE ${DERMIS_FUZZ_LIBS_${t}})
  target_compile_definitions(${exe} PRIVATE DERMIS_FUZZ_SCENES="${DERMIS_ROOT}/tests/scenes")
endforeach()
