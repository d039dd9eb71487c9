anamorph_add_test(fab_tests
  SOURCES validate_solid_test.cpp repair_solid_test.cpp hollow_test.cpp booleans_test.cpp
          measure_test.cpp export_test.cpp run_fab_test.cpp
  LIBS anamorph::fab)
target_include_directories(fab_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
