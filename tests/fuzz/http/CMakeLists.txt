# fuzz_http: libFuzzer target over the HTTP request parsing paths (request line, headers, query
# strings, raw, urlencoded and multipart bodies, pose and part lists) through an in-process
# server on loopback. With HP_FUZZ=ON (see tests/fuzz/fuzz.sh) it links libFuzzer; otherwise it
# replays corpus/ under ctest.
if(TARGET hp_http AND TARGET hp_model)
  add_executable(fuzz_http fuzz_http.c)
  target_link_libraries(fuzz_http PRIVATE hp_http hp_model)
  target_include_directories(fuzz_http PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../scene)
  if(HP_FUZZ)
    target_link_options(fuzz_http PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    target_compile_definitions(fuzz_http PRIVATE HP_FUZZ_REPLAY)
    add_test(NAME http.fuzz_replay COMMAND fuzz_http ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    set_tests_properties(http.fuzz_replay PROPERTIES TIMEOUT 120)
  endif()
endif()
