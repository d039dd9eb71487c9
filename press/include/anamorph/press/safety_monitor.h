#pragma once
// The press's safety checks, apart from the state machine: limits on
// pressure and its rate, sensor plausibility, gauge staleness and stuck
// readings, the PLC's watchdog echo, the pump against its identified model,
// and the volume balance (water injected against the dome's volume and the
// cavity's identified compliance) that finds leaks. Data in, a fault out.
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "anamorph/press/plant_identification.h"
#include "anamorph/press/press_config.h"

namespace anamorph::press {

struct RunFault {
  std::string code;     // MAX_PRESSURE, GAUGE_STALE, ... (docs/press.md)
  std::string message;  // the cause, with values
  double t_s = 0.0;
};

// The controller's view of the press in one loop (filtered signals).
struct Measurements {
  double t_s = 0.0;
  bool plc_ok = false;
  double pressure_bar = 0.0;
  double pressure_rate_bar_s = 0.0;
  double pump_feedback_l_min = 0.0;
  double volume_l = 0.0;  // totaliser (or integrated feedback)
  double fault_word = 0.0;
  bool has_vent_feedback = false;
  bool vent_feedback = false;
  bool has_watchdog_echo = false;
  double t_echo_s = 0.0;  // last change of the echo
  // Gauge times are those the samples were taken (read at the port), not loop times.
  bool have_height = false;
  bool new_height = false;       // new gauge samples arrived this loop
  double height_mm = 0.0;        // latest sample
  double t_height_sample_s = -1.0;
  double t_height_changed_s = 0.0;
  double height_filtered_mm = 0.0;    // mean over control.filter_window_s ...
  double t_height_filtered_s = -1.0;  // ... of samples taken at this mean time
  double height_rate_mm_s = 0.0;      // least-squares slope over the same samples
  double volume_at_height_l = 0.0;    // totaliser at the time of the latest height sample
  // The largest step between consecutive samples (of this loop's, and the one
  // before them) beyond what the rise explains: HEIGHT_JUMP. dt < 0: no pair.
  double step_from_mm = 0.0, step_to_mm = 0.0, step_dt_s = -1.0;
};

// What the state machine is doing, as far as the checks need to know.
struct SafetyContext {
  bool checks = false;           // the start-up checks (PLC fault word grace)
  double t_in_state_s = 0.0;
  bool stop_requested = false;
  double pump_command_l_min = 0.0;  // this loop's command
  bool vent_commanded_open = true;
  double t_vent_closed_s = 0.0;     // when the vent was last commanded closed
  bool balance = false;             // the volume balance applies (vent closed, cavity sealed)
  bool verify = false;              // forming: injected against the dome since the stroke began
  double verify_volume_l = 0.0, verify_height_mm = 0.0, verify_pressure_bar = 0.0, t_verify_s = 0.0;
};

class SafetyMonitor {
 public:
  SafetyMonitor(const PressConfig& config, double pressure_limit_bar, double period_s);
  // Once the purge has identified the pump: PUMP_FEEDBACK is checked from then on.
  void SetPumpModel(const PumpModel& model);
  // Once the first stroke has identified it: the leak balance runs from then on.
  void SetCompliance(double l_per_bar);
  double compliance_l_per_bar() const { return compliance_l_per_bar_; }
  // Call with every command written.
  void OnWrite(double t_s, double pump_command_l_min) { predictor_.Command(t_s, pump_command_l_min); }
  std::optional<RunFault> Check(const Measurements& m, const SafetyContext& ctx);
  double leak_rate_l_min() const { return leak_rate_l_min_; }
  double expected_pump_l_min() const { return expected_pump_l_min_; }

 private:
  std::optional<RunFault> CheckPump(const Measurements& m);
  std::optional<RunFault> CheckBalance(const Measurements& m, const SafetyContext& ctx);
  std::optional<RunFault> CheckVerify(const Measurements& m, const SafetyContext& ctx);

  PressConfig c_;
  double p_limit_ = 0.0;
  double period_ = 0.02;
  double die_radius_mm_ = 500.0;
  bool pump_known_ = false;
  PumpPredictor predictor_{PumpModel{}};
  double t_pump_ok_ = 0.0;
  double expected_pump_l_min_ = 0.0;
  bool compliance_known_ = false;
  double compliance_l_per_bar_ = 0.0;
  std::deque<std::pair<double, double>> balance_;  // (t, unaccounted water L)
  double leak_rate_l_min_ = 0.0;
  double t_leak_ = -1.0;
  double t_verify_bad_ = -1.0;
};

}  // namespace anamorph::press
