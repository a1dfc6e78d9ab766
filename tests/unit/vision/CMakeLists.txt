# Plain-C test of the hp_vision shim; linked as C++ because hp_vision is C++ over OpenCV.
if(TARGET hp_vision)
  add_executable(test_vision test_vision.c)
  target_link_libraries(test_vision PRIVATE hp_vision hp_testsupport ${MATH_LIBRARY})
  set_target_properties(test_vision PROPERTIES LINKER_LANGUAGE CXX)
  add_test(NAME vision.unit COMMAND test_vision)
  set_tests_properties(vision.unit PROPERTIES TIMEOUT 60)
endif()
