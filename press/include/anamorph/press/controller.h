#pragma once
// The press controller: one loop doing all I/O at a fixed rate on the
// hardware's clock, data in (PressHardware::Read), commands out (Write).
// A state machine checks -> purge (identifies the pump) -> fill -> form
// (identifies the compliance) -> approach -> hold -> unload -> settle ->
// [refit] -> (approach -> hold -> unload -> settle)* -> vent -> measure ->
// done, one step function per state; the SafetyMonitor turns any fault into
// faulted (vent commanded, latched), which ends once the vent is confirmed
// or its confirmation timed out. Writes DIR/run.csv as it goes, then
// DIR/summary.json and DIR/run.png.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/press/loop_stats.h"
#include "anamorph/press/material.h"
#include "anamorph/press/plant_identification.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/press_hardware.h"
#include "anamorph/press/safety_monitor.h"

namespace anamorph::press {

struct LogRow;

struct RunOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
  // Set from a SIGINT/SIGTERM handler (or a test): the run vents and faults.
  const std::atomic<bool>* stop = nullptr;
  // Progress lines (default: stderr unless quiet).
  std::function<void(const std::string&)> progress;
  double progress_interval_s = 1.0;
  // Called on the loop thread with every row written to run.csv (a live
  // dashboard); it must return at once, e.g. copy the row into a buffer.
  std::function<void(const LogRow&)> on_row;
  bool write_plot = true;
  // A faulted run in out_dir is latched: RunPress refuses to start again in
  // that folder unless reset is set (the operator's explicit reset).
  bool reset = false;
};

// Exit status of `anamorph press run` (docs/press.md).
enum RunExit : int { kRunDone = 0, kRunVented = 3, kRunVentNotConfirmed = 4 };

// What the purge and the first stroke measured of the plant.
struct PlantIdentificationSummary {
  PumpModel pump;               // identified = false until the purge ended
  bool compliance_identified = false;
  double compliance_l_per_bar = 0.0;
  double compliance_rms_l = 0.0;
  int compliance_samples = 0;
};

struct RunSummary {
  double target_height_mm = 0.0;
  double final_height_mm = -1.0;  // vented height at the end; -1 when not reached
  double max_height_mm = 0.0;     // highest measured (loaded) height
  double peak_pressure_bar = 0.0;
  std::string state;              // "done" or "faulted"
  std::vector<RunFault> faults;
  LoopStatsSummary loop;  // achieved rate and period jitter of the control loop
  double duration_s = 0.0;
  double pressure_limit_bar = 0.0;
  std::vector<double> loaded_heights_mm;    // after each hold
  std::vector<double> unloaded_heights_mm;  // each springback measurement, corrected to zero pressure
  std::vector<double> unloaded_raw_mm;      // as measured at the unload pressure
  double springback_mm = 0.0;               // first measured springback
  int steps = 0;                            // re-approach steps
  bool fitted = false;
  Material fitted_material;
  std::string notes;
  long modbus_transactions = 0;
  long modbus_failures = 0;
  PlantIdentificationSummary identification;
  double vent_commanded_t_s = -1.0;  // the vent commanded open for the end (fault or done); -1: never
  double vent_confirmed_t_s = -1.0;  // vent feedback open or pressure at zero after that; -1: never
  std::string vent_not_confirmed;    // what is known when the vent was not confirmed
  std::string hardware;              // PressHardware::Describe()
  bool vent_confirmed() const { return vent_confirmed_t_s >= 0.0; }
  // 0 done, 3 faulted and vented, 4 faulted with the vent not confirmed.
  int ExitStatus() const;
  std::string ToJson() const;
};

// Refuses (anamorph::Error) a configuration whose PLC watchdog timeout x
// maximum flow could raise the dome by more than the overshoot budget.
void CheckWatchdogBudget(const PressConfig& config);

// Runs the press over Modbus and the gauge of the configuration; never throws
// once the outputs are created (I/O errors are faults). Throws
// anamorph::Error for bad options before anything moves.
RunSummary RunPress(const PressConfig& config, const RunOptions& options);
// The same on any hardware (a simulated press runs in simulated time).
RunSummary RunPress(const PressConfig& config, const RunOptions& options, PressHardware& hardware);

}  // namespace anamorph::press
