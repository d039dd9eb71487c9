# Hydroforming press: register map, Modbus and serial I/O, bulge model,
# controller state machine, run log and the press simulator.
anamorph_add_module(press
  src/bulge_model.cpp
  src/controller.cpp
  src/dome_mesh.cpp
  src/dome_prediction.cpp
  src/calibrate.cpp
  src/gauge_reader.cpp
  src/loop_stats.cpp
  src/material.cpp
  src/modbus_client.cpp
  src/modbus_press_hardware.cpp
  src/plant_identification.cpp
  src/plc_io.cpp
  src/press_config.cpp
  src/press_physics.cpp
  src/register_codec.cpp
  src/run_log.cpp
  src/run_plot.cpp
  src/safety_monitor.cpp
  src/simulated_press.cpp
  src/simulator.cpp
  src/simulator_for_config.cpp
  src/swift_fit.cpp)
target_link_libraries(anamorph_press
  PUBLIC anamorph::mesh
  PRIVATE anamorph::chart nlohmann_json::nlohmann_json Ceres::ceres
          PkgConfig::MODBUS PkgConfig::LIBSERIAL util)
