#include "anamorph/press/simulated_press.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "anamorph/mesh/error.h"
#include "anamorph/press/simulator_for_config.h"

namespace anamorph::press {

void SimulatedPressOptions::Check() const {
  physics.Check();
  auto rule = [](bool ok, const std::string& what) {
    if (!ok) throw Error("simulated press: " + what);
  };
  rule(physics_rate_hz >= 100.0 && physics_rate_hz <= 20000.0, "physics_rate_hz must be in [100, 20000]");
  rule(gauge_rate_hz > 0.0 && gauge_rate_hz <= physics_rate_hz, "gauge_rate_hz must be in (0, physics_rate_hz]");
  rule(gauge_noise_mm >= 0.0 && pressure_noise_bar >= 0.0, "noise must be >= 0");
  rule(watchdog_timeout_s > 0.0, "watchdog_timeout_s must be > 0");
  rule(modbus_timeout_s > 0.0 && modbus_retries >= 0, "modbus_timeout_s must be > 0 and modbus_retries >= 0");
}

SimulatedPressOptions SimulatedPressFor(const PressConfig& c, double k_scale) {
  const SimulatorOptions wire = SimulatorOptionsFor(c, k_scale);
  SimulatedPressOptions o;
  o.physics = wire.physics;
  o.gauge_noise_mm = wire.gauge_noise_mm;
  o.pressure_noise_bar = wire.pressure_noise_bar;
  o.watchdog_timeout_s = wire.watchdog_timeout_ms / 1000.0;
  o.modbus_timeout_s = c.modbus.timeout_ms / 1000.0;
  o.modbus_retries = c.modbus.retries;
  o.has_inlet_valve = c.map.Has("inlet_valve");
  o.has_vent_feedback = c.map.Has("vent_valve_feedback");
  o.has_volume = c.map.Has("volume");
  o.has_watchdog_echo = c.map.Has("watchdog_echo");
  return o;
}

SimulatedPressOptions DrawPlant(const PressConfig& c, unsigned seed, const PlantRanges& r) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Log-uniform lag: as many slow pumps as fast ones per decade.
  const double lag = r.pump_time_constant_min_s * std::pow(r.pump_time_constant_max_s / r.pump_time_constant_min_s, u(rng));
  const double dead = r.pump_dead_time_max_s * u(rng);
  const double k_scale = 1.0 + r.material_off_max * (2.0 * u(rng) - 1.0);
  SimulatedPressOptions o = SimulatedPressFor(c, k_scale);
  o.physics.pump_time_constant_s = lag;
  o.physics.pump_dead_time_s = dead;
  o.seed = seed;
  return o;
}

SimulatedPress::SimulatedPress(const SimulatedPressOptions& options)
    : options_(options), physics_(options.physics), rng_(options.seed), retries_(options.modbus_retries) {
  options_.Check();
  fired_.assign(options_.faults.size(), false);
  inputs_ = PhysicsInputs{0.0, true, false};
}

IoStatus SimulatedPress::Open() {
  Advance(0.0);
  if (Active("server_gone")) return {IoError::kConnection, "simulated PLC: connection refused"};
  return IoStatus::Ok();
}

void SimulatedPress::Fire(const std::string& kind) {
  if (active_.count(kind)) return;
  active_.insert(kind);
  triggered_.push_back(kind);
  if (kind == "leak") physics_.StartLeak();
  if (kind == "burst") physics_.Burst();
  if (kind == "stuck_pump") physics_.StickPump();
}

void SimulatedPress::Inject(const std::string& kind) {
  ParseFaultSpec(kind);
  Fire(kind);
}

void SimulatedPress::Advance(double t_s) {
  const double dt = 1.0 / options_.physics_rate_hz;
  auto step_faults = [&] {
    const PhysicsState& s = physics_.state();
    for (size_t i = 0; i < options_.faults.size(); ++i) {
      if (fired_[i]) continue;
      const FaultSpec& f = options_.faults[i];
      if ((f.at_time_s < 0 && f.at_height_mm < 0) || (f.at_time_s >= 0 && s.t_s >= f.at_time_s) ||
          (f.at_height_mm >= 0 && s.height_mm >= f.at_height_mm)) {
        fired_[i] = true;
        Fire(f.kind);
      }
    }
  };
  step_faults();
  while (physics_.state().t_s + 0.5 * dt < t_s) {
    const double now = physics_.state().t_s;
    // PLC: vents, stops the pump and closes the inlet when the host stops refreshing.
    watchdog_tripped_ = !Active("watchdog_ignored") && watchdog_armed_ && now - t_watchdog_ > options_.watchdog_timeout_s;
    PhysicsInputs in = watchdog_tripped_ ? PhysicsInputs{0.0, true, !options_.has_inlet_valve} : inputs_;
    vent_open_ = in.vent_open;
    inlet_open_ = in.inlet_open;
    physics_.Step(dt, in);
    const PhysicsState& s = physics_.state();
    max_pressure_ = std::max(max_pressure_, s.pressure_bar);
    step_faults();
    // Gauge: samples at its own rate; a stall stops them, a stuck gauge repeats one value.
    if (s.t_s + 1e-12 >= next_gauge_s_) {
      next_gauge_s_ += 1.0 / options_.gauge_rate_hz;
      if (!Active("gauge_stall") && !Active("gauge_unplugged")) {
        double h = s.height_mm + (s.burst ? -10.0 : 0.0) + options_.gauge_noise_mm * noise_(rng_);
        if (Active("gauge_stuck")) {
          if (!gauge_frozen_value_set_) {
            gauge_frozen_value_set_ = true;
            gauge_frozen_value_ = h;
          }
          h = gauge_frozen_value_;
        }
        gauge_ = GaugeSample{h, s.t_s, ++gauge_sequence_, s.t_s};
        gauge_fresh_.push_back(*gauge_);
      }
    }
  }
}

IoStatus SimulatedPress::Silent(const char* what) {
  Advance(Now() + options_.modbus_timeout_s * (1 + retries_));
  ++failures_;
  return {IoError::kTimeout, std::string("simulated PLC: ") + what + " timed out (" + std::to_string(1 + retries_) + " attempts)"};
}

PressState SimulatedPress::Read() {
  ++transactions_;
  ++requests_;
  PressState r;
  if (Active("modbus_frozen") || Active("slow_replies")) {
    r.plc = Silent("read");
  } else if (Active("server_gone")) {
    ++failures_;
    r.plc = {IoError::kConnection, "simulated PLC: connection reset by peer"};
  } else if (Active("exception_replies")) {
    ++failures_;
    r.plc = {IoError::kException, "simulated PLC: exception 4 (slave or server failure)"};
  }
  r.t_s = Now();
  const PhysicsState& s = physics_.state();
  if (r.plc.ok()) {
    r.pressure_bar = Active("broken_pressure_wire") ? -options_.transducer_span_bar / 4.0
                                                      : s.pressure_bar + options_.pressure_noise_bar * noise_(rng_);
    r.pump_feedback_l_min = s.pump_flow_l_min;
    r.has_volume = options_.has_volume;
    r.volume_l = s.pumped_l;
    r.fault_word = watchdog_tripped_ ? 1.0 : 0.0;
    r.has_vent_feedback = options_.has_vent_feedback;
    r.vent_feedback = vent_open_;
    r.has_watchdog_echo = options_.has_watchdog_echo;
    r.watchdog_echo = watchdog_echo_;
  }
  if (Active("gauge_unplugged")) r.gauge = {IoError::kUnplugged, "simulated gauge: device unplugged"};
  r.height = gauge_;
  r.height_samples.swap(gauge_fresh_);
  gauge_fresh_.clear();
  return r;
}

IoStatus SimulatedPress::Write(const PressCommand& c) {
  ++transactions_;
  if (Active("modbus_frozen") || Active("slow_replies")) return Silent("write");
  if (Active("server_gone")) {
    ++failures_;
    return {IoError::kConnection, "simulated PLC: connection reset by peer"};
  }
  if (Active("exception_replies")) {
    ++failures_;
    return {IoError::kException, "simulated PLC: exception 4 (slave or server failure)"};
  }
  inputs_.pump_command_l_min = c.pump_l_min;
  if (c.write_vent) inputs_.vent_open = c.vent_open;
  if (c.write_inlet) inputs_.inlet_open = c.inlet_open;
  if (!options_.has_inlet_valve) inputs_.inlet_open = true;
  if (c.watchdog != watchdog_value_) {
    if (watchdog_value_ >= 0.0 || c.watchdog != 0) watchdog_armed_ = true;
    watchdog_value_ = c.watchdog;
    t_watchdog_ = Now();
    if (!Active("watchdog_ignored")) watchdog_echo_ = c.watchdog;
  }
  return IoStatus::Ok();
}

std::string SimulatedPress::Describe() const {
  std::ostringstream s;
  s << "simulated press (pump lag " << options_.physics.pump_time_constant_s << " s, dead time " << options_.physics.pump_dead_time_s
    << " s, K " << options_.physics.material.k_mpa << " MPa, seed " << options_.seed << ")";
  return s.str();
}

SimulatorSnapshot SimulatedPress::Snapshot() const {
  SimulatorSnapshot s;
  s.physics = physics_.state();
  s.vent_open = vent_open_;
  s.inlet_open = inlet_open_;
  s.pump_command_l_min = inputs_.pump_command_l_min;
  s.watchdog_tripped = watchdog_tripped_;
  s.max_pressure_bar = max_pressure_;
  s.requests = requests_;
  s.triggered = triggered_;
  return s;
}

}  // namespace anamorph::press
