# fuzz_blob: libFuzzer target over the component blob decoder (+ re-encode, validate, render).
# With HP_FUZZ=ON (see tests/fuzz/fuzz.sh) it links libFuzzer; otherwise it replays corpus/
# under ctest, and `fuzz_blob --make-seeds DIR SCENE.json...` regenerates seeds.
if(TARGET hp_store AND TARGET hp_scenefile)
  add_executable(fuzz_blob fuzz_blob.c)
  target_link_libraries(fuzz_blob PRIVATE hp_store hp_scenefile)
  target_include_directories(fuzz_blob PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../scene)
  if(HP_FUZZ)
    target_link_options(fuzz_blob PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    target_compile_definitions(fuzz_blob PRIVATE HP_FUZZ_REPLAY)
    add_test(NAME blob.fuzz_replay COMMAND fuzz_blob ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    set_tests_properties(blob.fuzz_replay PROPERTIES TIMEOUT 120)
  endif()
endif()
