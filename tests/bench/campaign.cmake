# tests/bench/campaign: the randomised differential campaign (included from tests/unit/stress,
# which defines st_support). CI runs a bounded fixed-seed slice; longer runs by hand:
#   build/.../tests/bench/campaign --scenes 5000000 --seed 100000000 --save DIR (one per core)
add_executable(campaign ${CMAKE_CURRENT_LIST_DIR}/campaign.c)
target_link_libraries(campaign PRIVATE st_support)
set_target_properties(campaign PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
# Seeds 1..20000 (about 20 s in a plain build, beside other tests); sanitizer builds run what
# fits in 90 s of them.
add_test(NAME stress.campaign COMMAND campaign --scenes 20000 --seed 1 --seconds 90)
