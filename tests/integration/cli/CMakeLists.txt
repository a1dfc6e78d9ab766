add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:handpose>)
add_test(NAME serve_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_serve.sh $<TARGET_FILE:handpose>)
