# The real `handpose serve` under hostile and heavy use (test_service.sh).
add_test(NAME service_limits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_service.sh $<TARGET_FILE:handpose>)
set_tests_properties(service_limits PROPERTIES TIMEOUT 900 LABELS http)
# A stop during start-up (test_stop_early.sh).
add_test(NAME service_stop_early COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_stop_early.sh $<TARGET_FILE:handpose>)
set_tests_properties(service_stop_early PROPERTIES TIMEOUT 120 LABELS http)
