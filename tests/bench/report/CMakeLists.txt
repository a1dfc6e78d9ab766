# `handpose bench report` end to end: every table filled, every plot written. Plain builds run
# the --quick report (under 10 minutes); sanitizer builds the --tiny one, which fills the same
# tables from smaller samples.
if(TARGET handpose)
  if(HP_SANITIZE)
    set(hp_report_mode tiny)
  else()
    set(hp_report_mode quick)
  endif()
  add_test(NAME bench_report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh $<TARGET_FILE:handpose>
            ${CMAKE_CURRENT_BINARY_DIR}/report-${hp_report_mode} ${hp_report_mode})
  set_tests_properties(bench_report PROPERTIES TIMEOUT 1500)
endif()

if(TARGET hp_bench)
  add_executable(test_svgplot test_svgplot.c)
  target_link_libraries(test_svgplot PRIVATE hp_bench hp_testsupport)
  add_test(NAME bench_svgplot COMMAND test_svgplot)
endif()
