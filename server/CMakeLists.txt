# render: the paper's runtime pipeline, pure C with no dependencies.
add_library(hp_render STATIC
  render/merge.c
  render/sweep.c
  render/qi.c
  render/polygons.c
  render/round.c
  render/validate.c
  render/render.c
  render/msg.c
)
target_include_directories(hp_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_link_libraries(hp_render PUBLIC ${MATH_LIBRARY})
target_sources(hp_render PRIVATE render/build.c render/split.c)

# Later layers; each owns its own CMakeLists.txt.
foreach(sub model search vision)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# Options and files shared by the subcommands and the benchmarks (cli.h).
add_library(hp_cli STATIC cli.c cli_file.c)
target_include_directories(hp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The handpose binary: main.c dispatches to the subcommands.
# Libraries of later layers (store/, api/) are defined after this file; CMake resolves the names.
add_executable(handpose main.c cmd_render.c cmd_mesh.c cmd_serve.c cmd_store.c)
target_link_libraries(handpose PRIVATE hp_scenefile hp_http hp_store hp_render)
target_link_libraries(handpose PRIVATE hp_search hp_cli)
target_sources(handpose PRIVATE cmd_health.c)

# Synthetic glove photographs (hp_synth_image.h): post-processing, encoding and the truth JSON.
add_library(hp_synth_image STATIC synth_image.c)
target_include_directories(hp_synth_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hp_synth_image PUBLIC hp_model hp_vision PkgConfig::CJSON)
target_sources(handpose PRIVATE cmd_synth.c)
target_link_libraries(handpose PRIVATE hp_synth_image)

# Image to pose: decode, segment, estimate, JSON (CLI `estimate` and POST /estimate).
add_library(hp_estimate_image STATIC estimate_image.c)
target_include_directories(hp_estimate_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hp_estimate_image PUBLIC hp_search hp_vision PkgConfig::CJSON)
target_sources(handpose PRIVATE cmd_estimate.c serve_estimate.c)
target_link_libraries(handpose PRIVATE hp_estimate_image)

# Benchmarks: handpose bench estimate|report (server/bench/), with the renderer benchmark's scene family.
add_library(hp_bench STATIC bench/bench_common.c bench/bench_estimate.c bench/bench_report.c
  bench/bench_raster.c bench/bench_space.c bench/svgplot.c ${PROJECT_SOURCE_DIR}/tests/bench/scenegen.c)
target_include_directories(hp_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench)
target_link_libraries(hp_bench PUBLIC hp_search hp_synth_image hp_model hp_vision hp_store hp_render hp_cli ${MATH_LIBRARY})
target_sources(handpose PRIVATE cmd_bench.c)
target_link_libraries(handpose PRIVATE hp_bench)
