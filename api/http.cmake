# api/http.cmake - the HTTP layer: server, routing, static files, metrics (hp_http).
add_library(hp_http STATIC
  ${CMAKE_CURRENT_LIST_DIR}/http.c
  ${CMAKE_CURRENT_LIST_DIR}/metrics.c
  ${CMAKE_CURRENT_LIST_DIR}/static.c)
target_include_directories(hp_http PUBLIC ${CMAKE_CURRENT_LIST_DIR})
set_target_properties(hp_http PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
find_package(Threads REQUIRED)
target_link_libraries(hp_http PUBLIC PkgConfig::MHD PkgConfig::CJSON Threads::Threads ${MATH_LIBRARY})
