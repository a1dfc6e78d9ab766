# Unit tests of the synthetic photographs (server/model/hp_synth.h, server/hp_synth_image.h):
# one program per file; linked as C++ where the OpenCV shim comes in.
if(TARGET hp_synth_image AND TARGET rt_support_base)
  foreach(t determinism ongrid segment errors roll_frame)
    add_executable(synth_test_${t} test_${t}.c)
    target_link_libraries(synth_test_${t} PRIVATE hp_synth_image hp_testsupport ${MATH_LIBRARY})
    set_target_properties(synth_test_${t} PROPERTIES LINKER_LANGUAGE CXX)
    add_test(NAME synth_${t} COMMAND synth_test_${t})
  endforeach()
  target_link_libraries(synth_test_ongrid PRIVATE rt_support_base hp_store)
  find_package(Threads REQUIRED)
  target_link_libraries(synth_test_determinism PRIVATE Threads::Threads)
  add_test(NAME synth_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:handpose>)
endif()
