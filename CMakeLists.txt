cmake_minimum_required(VERSION 3.20)
project(handpose VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON) # __int128 and M_PI need gnu11
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HP_WERROR "Treat warnings as errors" OFF)
option(HP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HP_BENCH "Build the benchmark programs under tests/bench" ON)
option(HP_TESTS "Build the tests" ON)
option(HP_GEOS_TESTS "Build the GEOS oracle tests (needs libgeos-dev)" ON)

add_compile_options(-Wall -Wextra)
# No fused multiply-add contraction: it rounds differently, and the quantised views, the
# database and the rendered doubles must not depend on the target (GCC contracts by default
# wherever FMA exists, e.g. aarch64 or -march=native on x86-64).
add_compile_options(-ffp-contract=off)
if(HP_WERROR)
  add_compile_options(-Werror)
endif()
if(HP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)
# Imported targets used by several directories (api/, store/, tests/).
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET GLOBAL libcjson)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET GLOBAL libmicrohttpd)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET GLOBAL sqlite3)

enable_testing()
add_subdirectory(server)
foreach(sub store api)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(HP_TESTS)
  add_subdirectory(tests)
endif()
