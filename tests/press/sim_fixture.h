#pragma once
// Test helper: a simulator started in-process on loopback (ephemeral TCP port,
// or RTU and gauge on pseudo-terminals), and a controller run against it.
#include <filesystem>
#include <string>
#include <vector>

#include "anamorph/press/controller.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/simulated_press.h"
#include "anamorph/press/simulator.h"
#include "anamorph/press/simulator_for_config.h"

namespace anamorph::press::testing {

inline std::filesystem::path ExampleConfigPath(const std::string& name = "press.json") {
  return std::filesystem::path(ANAMORPH_SOURCE_DIR) / "examples" / "press" / name;
}

inline std::filesystem::path TestOutDir(const std::string& name) {
  const auto dir = std::filesystem::path(ANAMORPH_BINARY_DIR) / "test_out" / "press" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Simulator options matching a configuration (true material = configured x k_scale).
inline SimulatorOptions SimOptionsFor(const PressConfig& c, double k_scale = 1.0) { return SimulatorOptionsFor(c, k_scale); }

struct SimRun {
  RunSummary summary;
  SimulatorSnapshot sim;
  std::filesystem::path out;
};

// Runs the press against the in-process simulated press, in simulated time.
inline SimRun RunSimulated(const PressConfig& c, const SimulatedPressOptions& so, const std::string& name, RunOptions ro = {}) {
  SimulatedPress press(so);
  ro.out_dir = TestOutDir(name);
  ro.quiet = true;
  SimRun r;
  r.out = ro.out_dir;
  r.summary = RunPress(c, ro, press);
  r.sim = press.Snapshot();
  return r;
}

// The wire simulator (real Modbus and pty I/O): starts it, points the configuration at it, runs the press.
inline SimRun RunAgainstSimulator(PressConfig c, SimulatorOptions so, const std::string& name, bool rtu = false) {
  so.tcp_url = rtu ? "" : "tcp://127.0.0.1:0";
  so.rtu_pty = rtu;
  PressSimulator sim(so);
  sim.Start();
  c.modbus.url = rtu ? "rtu:" + sim.rtu_device() + "?baud=115200" : sim.tcp_url();
  if (so.gauge_pty) c.gauge.device = sim.gauge_device();
  RunOptions ro;
  ro.out_dir = TestOutDir(name);
  ro.quiet = true;
  SimRun r;
  r.out = ro.out_dir;
  r.summary = RunPress(c, ro);
  r.sim = sim.Snapshot();
  sim.Stop();
  return r;
}

}  // namespace anamorph::press::testing
