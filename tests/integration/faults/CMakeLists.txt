add_executable(corrupt_blob corrupt_blob.c)
target_link_libraries(corrupt_blob PRIVATE PkgConfig::SQLITE)
add_test(NAME db_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_db_faults.sh
         $<TARGET_FILE:handpose> $<TARGET_FILE:corrupt_blob>)
set_tests_properties(db_faults PROPERTIES TIMEOUT 600)
