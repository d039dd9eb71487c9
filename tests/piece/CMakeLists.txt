anamorph_add_test(piece_tests
  SOURCES new_piece_test.cpp predicted_dome_test.cpp status_test.cpp report_test.cpp headless_chromium.cpp
  LIBS anamorph::piece anamorph::optics anamorph::press anamorph::fab nlohmann_json::nlohmann_json)
