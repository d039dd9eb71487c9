# The whole workshop loop as a user runs it: `anamorph demo`, then its report
# in a headless browser.
anamorph_add_test(e2e_tests
  SOURCES demo_test.cpp ${PROJECT_SOURCE_DIR}/tests/apps/run_command.cpp ${PROJECT_SOURCE_DIR}/tests/piece/headless_chromium.cpp
  LIBS nlohmann_json::nlohmann_json
  COST 140
  FIXTURES_SETUP demo_piece)  # its piece folder is what studio_browser_report opens
target_include_directories(e2e_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps ${PROJECT_SOURCE_DIR}/tests/piece)
target_compile_definitions(e2e_tests PRIVATE ANAMORPH_PROGRAM="$<TARGET_FILE:anamorph>")
add_dependencies(e2e_tests anamorph)
