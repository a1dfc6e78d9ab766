# model: the procedural hand, its meshes, view directions and the collision table (issue 3).
# preprocess.c is owned by someone else and joins the library when it appears.
file(GLOB hp_model_extra ${CMAKE_CURRENT_SOURCE_DIR}/preprocess.c)
add_library(hp_model STATIC
  mesh.c
  tri.c
  aabb.c
  tube.c
  palm.c
  hand.c
  hull.c
  views.c
  collide.c
  ${hp_model_extra}
)
set_target_properties(hp_model PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_include_directories(hp_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hp_model PUBLIC hp_render ${MATH_LIBRARY})
