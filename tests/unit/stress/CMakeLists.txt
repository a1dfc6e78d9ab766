# Stress suite of issue 8: stiff and extreme geometry, depth ties, extreme views and poses,
# metamorphic relations and a bounded differential campaign. One add_test per test file.
# pending/ holds reproducers of open renderer faults; CI does not run them.
if(TARGET rt_support_geos)
  add_library(st_support STATIC st_util.c)
  target_include_directories(st_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(st_support PUBLIC rt_support_geos ${MATH_LIBRARY})
  foreach(t test_stress_geometry test_stress_metamorphic test_stress_ties test_stress_scenefile)
    add_executable(${t} ${t}.c)
    target_link_libraries(${t} PRIVATE st_support)
    add_test(NAME stress.${t} COMMAND ${t})
  endforeach()
endif()
if(TARGET st_support)
  include(${CMAKE_CURRENT_SOURCE_DIR}/../../bench/campaign.cmake)
endif()
