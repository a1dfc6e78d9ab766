add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:handpose>)
add_test(NAME serve_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_serve.sh $<TARGET_FILE:handpose>)
add_test(NAME build_jobs_and_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_build.sh $<TARGET_FILE:handpose>)
set_tests_properties(build_jobs_and_kill PROPERTIES TIMEOUT 600)
