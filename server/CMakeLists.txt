# render: the paper's runtime pipeline, pure C with no dependencies.
add_library(hp_render STATIC
  render/merge.c
  render/sweep.c
  render/qi.c
  render/polygons.c
  render/validate.c
  render/render.c
)
target_include_directories(hp_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_link_libraries(hp_render PUBLIC ${MATH_LIBRARY})
target_sources(hp_render PRIVATE render/build.c)

# Later layers; each owns its own CMakeLists.txt.
foreach(sub model search vision)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
