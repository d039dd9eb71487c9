#pragma once
// The press dashboard of a piece: runs the press controller (against the
// press of PIECE/press.json, or an in-process simulator) into PIECE/press,
// keeps every logged sample for the live plots, and stops the run on
// request: the controller then vents and latches the run as faulted
// (STOPPED), exactly as on SIGINT.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "anamorph/piece/layout.h"
#include "anamorph/studio/background_job.h"

namespace anamorph::press {
class PressSimulator;
}

namespace anamorph::studio {

struct PressDashboardOptions {
  bool simulator = false;   // start a simulator on loopback for each run
  double time_scale = 1.0;  // its simulated seconds per second
  double watchdog_ms = 300.0;  // its PLC vents when the watchdog register is not refreshed for this long (wall time)
};

struct PressSample {
  double t_s = 0, pressure_bar = 0, height_mm = 0, volume_l = 0;
  std::string state;
  int vent = 0;       // vent valve feedback: 1 open
  std::string fault;  // code on the sample where it was raised
};

class PressDashboard {
 public:
  PressDashboard(piece::PieceLayout layout, PressDashboardOptions options);
  ~PressDashboard();

  // Starts a run; body {"reset": true} clears the latch of a faulted run.
  // RequestError 409 while one runs or without a press configuration.
  void Start(const std::string& json_body);
  // Requests the stop (thread-safe, never blocks): the run vents at its next loop.
  void Stop();
  // {"running", "state", "vent", "samples", "faults": [{"code", "message"}], "last": sample,
  //  "job": BackgroundJob status, "simulator": bool}
  std::string StatusJson() const;
  // The samples of run `run` from index `from` on, as a JSON array of
  // [t, p, h, v]; waits up to timeout_ms for a new one. When another run has
  // started since, sends that run from its start. Updates run and from for
  // the next call.
  std::string SamplesJson(int& run, size_t& from, int timeout_ms) const;
  size_t sample_count() const;
  // For tests and shutdown.
  void Wait() { job_.Wait(); }

 private:
  void OnRow(const PressSample& s);

  piece::PieceLayout layout_;
  PressDashboardOptions options_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  mutable std::condition_variable grown_;
  std::vector<PressSample> samples_;  // of the current (or last) run
  int runs_ = 0;
  std::vector<std::pair<std::string, std::string>> faults_;
  BackgroundJob job_{"press run"};
};

}  // namespace anamorph::studio
