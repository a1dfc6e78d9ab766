# tests/bench/campaign: the randomised differential campaign (included from tests/unit/stress,
# which defines st_support). CI runs a bounded fixed-seed slice; longer runs by hand:
#   build/.../tests/bench/campaign --scenes 10000000 --seed 1 --seconds 3600
add_executable(campaign ${CMAKE_CURRENT_LIST_DIR}/campaign.c)
target_link_libraries(campaign PRIVATE st_support)
set_target_properties(campaign PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
# 800 scenes (seeds 1..800; seed 1609 meets the open rounding finding, pending/README.md).
add_test(NAME stress.campaign COMMAND campaign --scenes 800 --seed 1 --seconds 60)
