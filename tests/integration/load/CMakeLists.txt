# 60 s of wrk per endpoint: errors and memory growth, not timings. Not under the sanitizers,
# whose server is too slow for the same load to mean the same. Alone: beside other tests the
# 64 queued /estimate requests outwait the server's 15 s request limit (seen with the cores
# shared 4 ways: 47 of 339 cut).
if(NOT HP_SANITIZE)
  add_test(NAME load_wrk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_load.sh $<TARGET_FILE:handpose>)
  set_tests_properties(load_wrk PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()
