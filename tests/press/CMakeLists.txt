anamorph_add_test(press_tests
  SOURCES register_codec_test.cpp bulge_model_test.cpp controller_test.cpp
  LIBS anamorph::press nlohmann_json::nlohmann_json)
