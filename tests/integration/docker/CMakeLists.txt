# The container without a Docker engine: the healthcheck subcommand (HEALTHCHECK's probe) and the
# runtime stage's packages against the built binary's shared libraries.
find_package(Threads REQUIRED)
add_executable(test_healthcheck test_healthcheck.c)
target_link_libraries(test_healthcheck PRIVATE hp_testsupport Threads::Threads)
add_test(NAME docker_healthcheck COMMAND test_healthcheck $<TARGET_FILE:handpose>)
set_tests_properties(docker_healthcheck PROPERTIES TIMEOUT 120)
add_test(NAME docker_runtime_deps
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_runtime_deps.sh $<TARGET_FILE:handpose>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(docker_runtime_deps PROPERTIES TIMEOUT 300)
