# One add_test per test file. Each area below owns its CMakeLists.txt.
set(HP_FIXTURES ${CMAKE_SOURCE_DIR}/../shared/fixtures)
add_library(hp_testsupport INTERFACE)
target_include_directories(hp_testsupport INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

file(GLOB hp_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*/* ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT hp_test_dirs)
foreach(dir ${hp_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Whole hand poses against the z-buffer oracle: a fixed-seed subset in CI (`pose_check` with
# HP_POSES=2000 is the full run the README reports).
if(TARGET hp_model)
  add_executable(pose_check bench/pose_check.c)
  target_link_libraries(pose_check PRIVATE hp_model rt_support_base hp_testsupport)
  target_include_directories(pose_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  add_test(NAME model_pose_render COMMAND pose_check)
  set_tests_properties(model_pose_render PROPERTIES ENVIRONMENT "HP_POSES=100;HP_PIXELS=1024;HP_MAX_FAIL_PCT=3")
  if(HP_BENCH)
    add_executable(bench_pose bench/bench_pose.c)
    target_link_libraries(bench_pose PRIVATE hp_model rt_support_base)
    target_include_directories(bench_pose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  endif()
endif()
