# The real `handpose serve` under hostile and heavy use (test_service.sh).
add_test(NAME service_limits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_service.sh $<TARGET_FILE:handpose>)
set_tests_properties(service_limits PROPERTIES TIMEOUT 900 LABELS http)
