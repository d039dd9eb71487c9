anamorph_add_test(press_tests
  SOURCES register_codec_test.cpp bulge_model_test.cpp press_config_test.cpp press_physics_test.cpp
          simulator_test.cpp run_log_test.cpp controller_test.cpp safety_test.cpp
          calibrate_test.cpp dome_mesh_test.cpp sweep_test.cpp gauge_reader_test.cpp run_plot_test.cpp
  LIBS anamorph::press nlohmann_json::nlohmann_json PkgConfig::MODBUS)

# The command-line program as a user runs it (needs the anamorph program).
anamorph_add_test(press_cli_tests
  SOURCES cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  COST 8)
add_dependencies(press_cli_tests anamorph)
