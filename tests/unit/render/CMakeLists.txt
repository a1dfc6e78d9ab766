# Renderer oracle tests and the scene-file tests. GEOS is a test-only dependency (the oracle).
set(rt_support ${CMAKE_CURRENT_SOURCE_DIR}/../../support)
set(rt_scenes ${CMAKE_CURRENT_SOURCE_DIR}/../../fixtures/render)

add_library(rt_support_base STATIC ${rt_support}/rt_flat.c ${rt_support}/rt_zbuf.c
                                   ${rt_support}/rt_boundary.c)
target_link_libraries(rt_support_base PUBLIC hp_render hp_testsupport ${MATH_LIBRARY})

# The repair of output rings after their rounding (an internal of render/).
add_executable(test_round test_round.c)
target_link_libraries(test_round hp_render hp_testsupport)
add_test(NAME render_round COMMAND test_round)

# The sweep's integer key of a point against the exact order of points (internals of render/).
add_executable(test_exact test_exact.c)
target_link_libraries(test_exact hp_render hp_testsupport)
add_test(NAME render_exact COMMAND test_exact)

# What the validator demands beyond well-formed curves: presplit flag, exact box, fold data.
add_executable(test_validate test_validate.c)
target_link_libraries(test_validate hp_render hp_testsupport)
add_test(NAME render_validate COMMAND test_validate)

add_executable(test_zbuf test_zbuf.c)
target_link_libraries(test_zbuf rt_support_base)
add_test(NAME render_zbuf COMMAND test_zbuf)

if(TARGET hp_scenefile)
  add_executable(test_scenefile test_scenefile.c)
  target_link_libraries(test_scenefile hp_scenefile rt_support_base)
  add_test(NAME render_scenefile COMMAND test_scenefile)
  # Every allocation of the render library made to fail in turn (the allocator wrapped).
  add_executable(test_render_oom test_render_oom.c)
  target_link_libraries(test_render_oom hp_scenefile hp_render hp_testsupport)
  target_compile_definitions(test_render_oom PRIVATE RT_SCENES="${rt_scenes}")
  target_link_options(test_render_oom PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
  add_test(NAME render_oom COMMAND test_render_oom)
  # The peak of live heap bytes during renders of crossing squares (the allocator wrapped).
  add_executable(test_render_scale test_render_scale.c)
  target_link_libraries(test_render_scale hp_scenefile hp_render hp_testsupport)
  target_link_options(test_render_scale PRIVATE
                      -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free)
  add_test(NAME render_scale COMMAND test_render_scale)
endif()

if((NOT DEFINED HP_GEOS_TESTS OR HP_GEOS_TESTS) AND TARGET hp_scenefile)
  pkg_check_modules(GEOS REQUIRED IMPORTED_TARGET geos)
  add_library(rt_support_geos STATIC ${rt_support}/rt_geos.c ${rt_support}/rt_check.c
                                     ${rt_support}/rt_case.c ${rt_support}/rt_geojson.c)
  target_link_libraries(rt_support_geos PUBLIC rt_support_base hp_scenefile PkgConfig::GEOS
                                               PkgConfig::CJSON)
  # Failing random cases are written here (shrunk) for a developer to move into fixtures/render.
  set(rt_defs RT_FAIL_DIR="${CMAKE_CURRENT_BINARY_DIR}/failures" RT_SCENES="${rt_scenes}"
              HP_FIXTURES="${HP_FIXTURES}")
  foreach(t render_random render_degenerate render_fixtures render_replay render_oracle)
    add_executable(test_${t} test_${t}.c)
    target_link_libraries(test_${t} rt_support_geos)
    target_compile_definitions(test_${t} PRIVATE ${rt_defs})
    add_test(NAME ${t} COMMAND test_${t})
  endforeach()
endif()

# Concurrent renders, one renderer per thread, against one thread's results (hand poses too).
if(TARGET hp_model)
  find_package(Threads REQUIRED)
  add_executable(test_render_threads test_render_threads.c)
  target_link_libraries(test_render_threads rt_support_base hp_model Threads::Threads)
  add_test(NAME render_threads COMMAND test_render_threads)
endif()
