# model: the procedural hand, its meshes, view directions, the collision table, and the
# preprocessing of meshes into renderer components (issue 3).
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
  simplify.c
  preprocess.c
  entry.c
  pose.c
  raster.c
  synth.c
)
set_target_properties(hp_model PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_include_directories(hp_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hp_model PUBLIC hp_render ${MATH_LIBRARY})
find_package(Threads REQUIRED)
target_link_libraries(hp_model PUBLIC Threads::Threads)
