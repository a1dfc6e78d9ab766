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
