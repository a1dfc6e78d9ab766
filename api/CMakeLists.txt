# api/: JSON (cJSON), SVG and the HTTP service (libmicrohttpd). Each concern in its own .cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/scenefile.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/http.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/routes.cmake OPTIONAL)
