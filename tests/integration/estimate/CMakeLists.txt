add_test(NAME estimate_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_estimate_api.sh $<TARGET_FILE:handpose>)
set_tests_properties(estimate_end_to_end PROPERTIES TIMEOUT 600)
