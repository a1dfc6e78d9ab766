# HTTP integration tests: a real server on 127.0.0.1:0, spoken to with libcurl and raw sockets.
pkg_check_modules(HP_HTTP_TEST_CURL REQUIRED IMPORTED_TARGET libcurl)
pkg_check_modules(HP_HTTP_TEST_CJSON REQUIRED IMPORTED_TARGET libcjson)
foreach(t status multipart static metrics concurrency slowloris shutdown)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_http_${t}.c)
    add_executable(test_http_${t} test_http_${t}.c)
    target_link_libraries(test_http_${t} PRIVATE hp_http hp_testsupport
                          PkgConfig::HP_HTTP_TEST_CURL PkgConfig::HP_HTTP_TEST_CJSON)
    add_test(NAME http_${t} COMMAND test_http_${t})
    set_tests_properties(http_${t} PROPERTIES TIMEOUT 60 LABELS http)
  endif()
endforeach()
