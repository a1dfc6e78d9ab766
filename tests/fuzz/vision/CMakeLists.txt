# fuzz_decode: libFuzzer target over probe + decode + segment. With HP_FUZZ=ON (clang, e.g.
# -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++) it links libFuzzer; run it as
#   fuzz_decode -max_len=65536 scratch/ tests/fuzz/vision/corpus/
# (libFuzzer writes new inputs into the first folder). Otherwise it is a corpus replayer that
# ctest runs over the committed seeds. make_seeds regenerates those seeds.
if(TARGET hp_vision)
  add_executable(fuzz_decode fuzz_decode.c)
  target_link_libraries(fuzz_decode PRIVATE hp_vision)
  set_target_properties(fuzz_decode PROPERTIES LINKER_LANGUAGE CXX)
  if(HP_FUZZ)
    target_compile_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    target_compile_definitions(fuzz_decode PRIVATE HP_FUZZ_REPLAY)
    add_test(NAME vision.fuzz_replay COMMAND fuzz_decode ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    set_tests_properties(vision.fuzz_replay PROPERTIES TIMEOUT 60)
  endif()

  add_executable(make_seeds make_seeds.c)
  target_link_libraries(make_seeds PRIVATE hp_vision)
  set_target_properties(make_seeds PROPERTIES LINKER_LANGUAGE CXX)
endif()
