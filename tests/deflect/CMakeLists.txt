anamorph_add_test(deflect_tests
  SOURCES
    bad_input_test.cpp
    calibration_test.cpp
    geometry_test.cpp
    measurement_test.cpp
    rig_test.cpp
  LIBS anamorph::deflect nlohmann_json::nlohmann_json opencv_core)
target_include_directories(deflect_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
