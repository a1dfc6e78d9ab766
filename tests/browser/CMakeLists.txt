# The page (web/) in headless Chromium against the real `handpose serve`: Debian's chromium driven
# by playwright-core, which tests/run.sh installs with `npm ci` into tests/browser/node_modules.
# Nothing is optional: a missing node, chromium or playwright-core fails the test.
find_program(HP_NODE NAMES node nodejs)
if(NOT HP_NODE)
  set(HP_NODE node) # ctest then reports the missing program as a failed test
endif()
add_test(NAME browser_page COMMAND ${HP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/page_test.mjs)
set_tests_properties(browser_page PROPERTIES
  TIMEOUT 900
  LABELS browser
  ENVIRONMENT "HP_HANDPOSE=$<TARGET_FILE:handpose>;HP_WEB=${CMAKE_SOURCE_DIR}/web;HP_OUT=${CMAKE_CURRENT_BINARY_DIR}")
