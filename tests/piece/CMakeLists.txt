anamorph_add_test(piece_tests
  SOURCES deflect_step_test.cpp demo_deflect_test.cpp new_piece_test.cpp photo_scan_step_test.cpp predicted_dome_test.cpp status_test.cpp report_test.cpp
          headless_chromium.cpp ${PROJECT_SOURCE_DIR}/tests/scan/photo_scene.cpp
  LIBS anamorph::piece anamorph::optics anamorph::press anamorph::fab nlohmann_json::nlohmann_json
       opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco)
# The rendered photo scenes of the scan tests.
target_include_directories(piece_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/scan)
target_include_directories(piece_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The demo's internal steps (piece/src) are tested on their own too.
target_include_directories(piece_tests PRIVATE ${PROJECT_SOURCE_DIR}/piece/src)
