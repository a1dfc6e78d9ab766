# fuzz_scene: libFuzzer target over scene JSON parse + render + JSON/SVG output. With HP_FUZZ=ON
# (clang; tests/fuzz/fuzz.sh configures that build, instrumenting the libraries too) it links
# libFuzzer; otherwise it replays the committed corpus under ctest.
if(TARGET hp_scenefile)
  add_executable(fuzz_scene fuzz_scene.c ${PROJECT_SOURCE_DIR}/tests/support/rt_boundary.c)
  target_link_libraries(fuzz_scene PRIVATE hp_scenefile)
  target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  if(HP_FUZZ)
    target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    target_compile_definitions(fuzz_scene PRIVATE HP_FUZZ_REPLAY)
    add_test(NAME scene.fuzz_replay COMMAND fuzz_scene ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    set_tests_properties(scene.fuzz_replay PROPERTIES TIMEOUT 120)
  endif()
endif()

# A bounded fuzz of every target in CI when clang and libFuzzer are installed (docker/packages/
# test.txt lists them): tests/fuzz/fuzz.sh builds its own clang tree and fuzzes each target for
# a minute. Only in the plain build (the ASan build would run it a second time).
find_program(HP_CLANG clang)
file(GLOB HP_LIBFUZZER /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a)
if(NOT HP_FUZZ AND NOT HP_SANITIZE AND HP_CLANG AND HP_LIBFUZZER)
  add_test(NAME fuzz.bounded COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz.sh --seconds 60
                                     --build ${CMAKE_BINARY_DIR}/fuzz-clang)
  set_tests_properties(fuzz.bounded PROPERTIES TIMEOUT 1800 RUN_SERIAL TRUE)
endif()
