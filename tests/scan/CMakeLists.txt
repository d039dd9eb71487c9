anamorph_add_test(scan_tests
  SOURCES io_test.cpp pipeline_test.cpp
  LIBS anamorph::scan)
target_include_directories(scan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
