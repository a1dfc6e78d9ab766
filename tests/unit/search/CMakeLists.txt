# Unit tests of server/search/: one program per file, each building its small database once.
if(TARGET hp_search)
  foreach(t feature vptree estimate damaged polyfill)
    add_executable(search_test_${t} test_${t}.c)
    target_link_libraries(search_test_${t} PRIVATE hp_search hp_testsupport)
    add_test(NAME search_test_${t} COMMAND search_test_${t})
    set_tests_properties(search_test_${t} PROPERTIES TIMEOUT 900)
  endforeach()
  # vptree.c itself, built into the test with the pose renderer replaced by a feature table
  add_executable(search_test_vptree_ties test_vptree_ties.c)
  target_link_libraries(search_test_vptree_ties PRIVATE hp_search hp_testsupport)
  target_include_directories(search_test_vptree_ties PRIVATE ${PROJECT_SOURCE_DIR}/server/search)
  add_test(NAME search_test_vptree_ties COMMAND search_test_vptree_ties)
endif()
