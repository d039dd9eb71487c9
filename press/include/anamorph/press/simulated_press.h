#pragma once
// A simulated press in process: the plant physics of PressPhysics (the same
// that drives the wire simulator) stepped in simulated time, a PLC with its
// watchdog, a gauge sampling at its own rate, sensor noise and the
// simulator's injectable faults (plus modbus_frozen: the PLC stops
// answering). A controller run against it is deterministic and runs as fast
// as the machine allows, whatever its load.
#include <random>
#include <set>
#include <string>
#include <vector>

#include "anamorph/press/press_config.h"
#include "anamorph/press/press_hardware.h"
#include "anamorph/press/press_physics.h"
#include "anamorph/press/simulator.h"

namespace anamorph::press {

struct SimulatedPressOptions {
  PhysicsOptions physics;
  double physics_rate_hz = 500.0;      // plant integration steps per simulated second (as the wire simulator)
  double gauge_rate_hz = 100.0;        // gauge samples per second
  double gauge_noise_mm = 0.05;        // standard deviations
  double pressure_noise_bar = 0.003;
  double watchdog_timeout_s = 0.1;     // the PLC vents when the watchdog register stops changing
  double modbus_timeout_s = 0.1;       // what a transaction to a silent PLC costs
  int modbus_retries = 2;              // extra attempts per transaction (0 after the controller's fault)
  double transducer_span_bar = 25.0;   // a broken 4-20 mA wire reads -span/4
  bool has_inlet_valve = true;         // without one, water flows whenever the pump runs
  bool has_vent_feedback = true;
  bool has_volume = true;              // pump totaliser register
  bool has_watchdog_echo = true;
  unsigned seed = 1;
  std::vector<FaultSpec> faults;
  void Check() const;
};

// The simulated press matching a configuration (true material K = configured x k_scale).
SimulatedPressOptions SimulatedPressFor(const PressConfig& config, double k_scale = 1.0);

// A plant never seen before: the pump's lag, dead time and the true material
// drawn from the given ranges with `seed` (uniform).
struct PlantRanges {
  double pump_time_constant_min_s = 0.05, pump_time_constant_max_s = 1.0;
  double pump_dead_time_max_s = 0.2;
  double material_off_max = 0.2;  // true K within +-this fraction of the prior
};
SimulatedPressOptions DrawPlant(const PressConfig& config, unsigned seed, const PlantRanges& ranges = {});

class SimulatedPress : public PressHardware {
 public:
  explicit SimulatedPress(const SimulatedPressOptions& options);
  IoStatus Open() override;
  PressState Read() override;
  IoStatus Write(const PressCommand& command) override;
  void Close() override {}
  double Now() const override { return physics_.state().t_s; }
  void WaitUntil(double t_s) override { Advance(t_s); }
  bool RealTime() const override { return false; }
  void OnFault() override { retries_ = 0; }
  long transactions() const override { return transactions_; }
  long failures() const override { return failures_; }
  std::string Describe() const override;

  SimulatorSnapshot Snapshot() const;
  void Inject(const std::string& kind);  // fire a fault now
  const SimulatedPressOptions& options() const { return options_; }

 private:
  void Advance(double t_s);
  void Fire(const std::string& kind);
  bool Active(const std::string& kind) const { return active_.count(kind) != 0; }
  // A transaction to a PLC that does not answer: the clock runs for its timeouts.
  IoStatus Silent(const char* what);

  SimulatedPressOptions options_;
  PressPhysics physics_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::vector<bool> fired_;
  std::set<std::string> active_;
  std::vector<std::string> triggered_;
  PhysicsInputs inputs_;         // as last written by the host
  bool vent_open_ = true;        // actual valve (commanded or forced by the watchdog)
  bool inlet_open_ = false;
  double watchdog_value_ = -1.0;
  double watchdog_echo_ = 0.0;
  double t_watchdog_ = 0.0;
  bool watchdog_armed_ = false, watchdog_tripped_ = false;
  double next_gauge_s_ = 0.0;
  std::optional<GaugeSample> gauge_;
  std::vector<GaugeSample> gauge_fresh_;  // taken since the last Read
  long gauge_sequence_ = 0;
  bool gauge_frozen_value_set_ = false;
  double gauge_frozen_value_ = 0.0;
  double max_pressure_ = 0.0;
  int retries_ = 2;
  long transactions_ = 0, failures_ = 0, requests_ = 0;
};

}  // namespace anamorph::press
