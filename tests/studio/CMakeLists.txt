# Server and library tests (GoogleTest), and browser tests (Playwright on
# Debian's chromium, run by node's test runner; screenshots kept in
# build/test_out/studio/browser). report.test.mjs checks the piece report's
# charts: it shares the browser set-up and Chart.js's inspection here.
anamorph_add_test(studio_tests
  SOURCES editor_state_test.cpp latest_wins_test.cpp access_test.cpp piece_files_test.cpp server_api_test.cpp stereo_api_test.cpp new_piece_test.cpp
          press_dashboard_test.cpp fringe_api_test.cpp
  LIBS anamorph::studio anamorph::press anamorph::deflect PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json)
add_dependencies(studio_tests studio_web)

find_program(NODE_EXECUTABLE node)
set(STUDIO_CHROMIUM /usr/bin/chromium CACHE FILEPATH "Chromium for the studio's browser tests")
if(NODE_EXECUTABLE)
  foreach(spec editor new_piece press report fringes)
    add_test(NAME studio_browser_${spec} COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${spec}.test.mjs)
    set_tests_properties(studio_browser_${spec} PROPERTIES
      TIMEOUT 300
      COST 20
      ENVIRONMENT "ANAMORPH_PROGRAM=$<TARGET_FILE:anamorph>;ANAMORPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};STUDIO_NODE_MODULES=${STUDIO_NODE_MODULES};STUDIO_CHROMIUM=${STUDIO_CHROMIUM};STUDIO_ARTIFACTS=${PROJECT_BINARY_DIR}/test_out/studio/browser")
  endforeach()
  # The report test opens the piece the end-to-end demo test made (the whole
  # loop), rather than running the loop a second time.
  set_tests_properties(studio_browser_report PROPERTIES FIXTURES_REQUIRED demo_piece)
  set_property(TEST studio_browser_report APPEND PROPERTY ENVIRONMENT "DEMO_PIECE=${PROJECT_BINARY_DIR}/test_output/e2e/demo")
endif()
