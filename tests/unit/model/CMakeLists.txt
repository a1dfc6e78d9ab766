# Unit tests of server/model: one program per file.
foreach(t test_mesh test_views test_collide test_simplify test_hidden test_entry_view test_preprocess
    test_solids test_pose_parse)
  add_executable(model_${t} ${t}.c)
  target_link_libraries(model_${t} PRIVATE hp_model hp_testsupport)
  if(t STREQUAL test_preprocess OR t STREQUAL test_solids OR t STREQUAL test_hidden)
    target_link_libraries(model_${t} PRIVATE rt_support_base)
  endif()
  add_test(NAME model_${t} COMMAND model_${t})
endforeach()
