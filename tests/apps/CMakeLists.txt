# Tests of the `anamorph` program itself: exit codes, messages, outputs.
anamorph_add_test(apps_tests SOURCES sculpt_command_test.cpp optimize_command_test.cpp help_test.cpp broken_files_test.cpp
  fab_command_test.cpp water_jar_cast_test.cpp deflect_command_test.cpp run_command.cpp
  LIBS nlohmann_json::nlohmann_json
  COST 8)
target_compile_definitions(apps_tests PRIVATE ANAMORPH_PROGRAM="$<TARGET_FILE:anamorph>")
add_dependencies(apps_tests anamorph)
