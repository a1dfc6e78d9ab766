# vision: the C++17 shim over OpenCV 4.6 (core, imgproc, imgcodecs) behind the plain-C hp_vision.h.
# Debian 12 ships neither OpenCVConfig.cmake nor an opencv4.pc for just these modules, so the
# headers and libraries are located directly.
find_path(HP_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(mod core imgproc imgcodecs)
  find_library(HP_OPENCV_${mod}_LIBRARY opencv_${mod} REQUIRED)
endforeach()

# libFuzzer builds (clang only): instrument the shim for coverage; tests/fuzz/vision links the
# fuzzer runtime. Off by default, where the fuzz target is a corpus replayer run by ctest.
option(HP_FUZZ "Build libFuzzer targets (needs clang and libclang-rt-14-dev)" OFF)

add_library(hp_vision STATIC vision.cpp)
set_target_properties(hp_vision PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                           CXX_EXTENSIONS OFF)
target_include_directories(hp_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(hp_vision SYSTEM PRIVATE ${HP_OPENCV_INCLUDE_DIR})
# PUBLIC: a static library's users link OpenCV (and, through it, the C++ runtime) themselves.
target_link_libraries(hp_vision PUBLIC ${HP_OPENCV_imgcodecs_LIBRARY}
                      ${HP_OPENCV_imgproc_LIBRARY} ${HP_OPENCV_core_LIBRARY})
if(HP_FUZZ)
  target_compile_options(hp_vision PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
