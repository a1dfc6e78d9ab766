# search: features, the pose set and component library, the vantage-point tree, strategies.
add_library(hp_search STATIC polyfill.c feature.c poseset.c topk.c vptree.c greedy.c estimate.c index.c ongrid.c)
set_target_properties(hp_search PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_include_directories(hp_search PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hp_search PUBLIC hp_store hp_model hp_render ${MATH_LIBRARY})
