# hp_scenefile: the scene-file format of `handpose render --scene` (JSON in, JSON/SVG out).
add_library(hp_scenefile STATIC
  ${CMAKE_CURRENT_LIST_DIR}/scene_json.c
  ${CMAKE_CURRENT_LIST_DIR}/svg.c
)
target_include_directories(hp_scenefile PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(hp_scenefile PUBLIC hp_render PkgConfig::CJSON ${MATH_LIBRARY})
