# Unit tests of store/: one program per file. test_store also compiles server/cmd_store.c to
# drive `handpose build` / `handpose stats` through their entry points.
if(TARGET hp_store)
  add_executable(store_test_blob test_blob.c)
  target_link_libraries(store_test_blob PRIVATE hp_store hp_testsupport)
  add_test(NAME store_test_blob COMMAND store_test_blob)
  add_executable(store_test_store test_store.c ${CMAKE_SOURCE_DIR}/server/cmd_store.c)
  target_link_libraries(store_test_store PRIVATE hp_store hp_search hp_cli hp_testsupport)
  add_test(NAME store_test_store COMMAND store_test_store)
  set_tests_properties(store_test_blob store_test_store PROPERTIES TIMEOUT 300)
endif()
