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
  set_tests_properties(model_pose_render PROPERTIES ENVIRONMENT "HP_POSES=100;HP_PIXELS=1024")
  if(HP_BENCH)
    add_executable(bench_pose bench/bench_pose.c)
    target_link_libraries(bench_pose PRIVATE hp_search rt_support_base)
    target_include_directories(bench_pose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
    # bench_pose --ab: the renderer of another git revision (its server/render/, same flags) in
    # the same program, timed on the same poses in alternating blocks: on a shared machine the
    # only comparison whose noise is below a few percent. The component format must not differ.
    set(HP_BENCH_BASELINE "" CACHE STRING "git revision whose renderer bench_pose --ab times against")
    if(HP_BENCH_BASELINE)
      set(base ${CMAKE_CURRENT_BINARY_DIR}/baseline)
      file(REMOVE_RECURSE ${base})
      file(MAKE_DIRECTORY ${base})
      execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} archive ${HP_BENCH_BASELINE} server/render
                      COMMAND tar -x -C ${base} RESULT_VARIABLE rc)
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR "HP_BENCH_BASELINE=${HP_BENCH_BASELINE}: git archive failed")
      endif()
      file(GLOB base_src ${base}/server/render/*.c)
      add_library(hp_render_base_raw STATIC ${base_src})
      target_include_directories(hp_render_base_raw PRIVATE ${base}/server/render)
      set(base_lib ${CMAKE_CURRENT_BINARY_DIR}/libhp_render_base.a)
      add_custom_command(OUTPUT ${base_lib}
        COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bench/prefix_syms.sh
                $<TARGET_FILE:hp_render_base_raw> ${base_lib}
        DEPENDS hp_render_base_raw bench/prefix_syms.sh VERBATIM)
      add_custom_target(hp_render_base DEPENDS ${base_lib})
      add_dependencies(bench_pose hp_render_base)
      target_link_libraries(bench_pose PRIVATE ${base_lib} ${MATH_LIBRARY})
      target_compile_definitions(bench_pose PRIVATE HP_BENCH_BASELINE="${HP_BENCH_BASELINE}")
      # against itself (CI builds with HEAD): the harness must see identical output
      add_test(NAME bench_pose_ab COMMAND bench_pose --views 1 --poses 400 --no-zbuf --ab)
      set_tests_properties(bench_pose_ab PROPERTIES PASS_REGULAR_EXPRESSION "outputs identical")
    endif()
    add_executable(bench_tess bench/bench_tess.c)
    target_link_libraries(bench_tess PRIVATE hp_model rt_support_base)
    target_include_directories(bench_tess PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
    add_executable(bench_store bench/bench_store.c)
    target_link_libraries(bench_store PRIVATE hp_store)
    target_include_directories(bench_store PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
    add_executable(bench_decode bench/bench_decode.c)
    target_link_libraries(bench_decode PRIVATE hp_estimate_image hp_synth_image hp_store)
    target_include_directories(bench_decode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  endif()
endif()
