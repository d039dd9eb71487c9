#pragma once
// The press controller: one loop thread doing all I/O at a fixed rate,
// a state machine idle -> checks -> fill -> form -> approach -> hold ->
// unload -> (approach -> hold -> unload)* -> vent -> done, and any fault ->
// faulted (vented, latched). Writes DIR/run.csv as it goes, then
// DIR/summary.json and DIR/run.png.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/press/material.h"
#include "anamorph/press/press_config.h"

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

struct RunFault {
  std::string code;     // MAX_PRESSURE, GAUGE_STALE, ... (docs/press.md)
  std::string message;  // the cause, with values
  double t_s = 0.0;
};

struct RunSummary {
  double target_height_mm = 0.0;
  double final_height_mm = -1.0;  // vented height at the end; -1 when not reached
  double max_height_mm = 0.0;     // highest measured (loaded) height
  double peak_pressure_bar = 0.0;
  std::string state;              // "done" or "faulted"
  std::vector<RunFault> faults;
  double loop_rate_hz = 0.0;
  double loop_period_p50_ms = 0.0;
  double loop_period_p99_ms = 0.0;
  double loop_period_max_ms = 0.0;
  long loops = 0;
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
  std::string ToJson() const;
};

// Runs the press; never throws once the outputs are created (I/O errors are
// faults). Throws anamorph::Error for bad options before anything moves.
RunSummary RunPress(const PressConfig& config, const RunOptions& options);

}  // namespace anamorph::press
