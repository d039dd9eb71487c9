#pragma once
// Achieved loop rate and period jitter of a fixed-rate loop.
#include <vector>

namespace anamorph::press {

struct LoopStatsSummary {
  long loops = 0;
  double rate_hz = 0.0;
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;  // of the loop period
};

class LoopStats {
 public:
  // Call once per loop with the loop's start time (seconds, monotonic).
  void Tick(double t_s);
  LoopStatsSummary Summarize() const;

 private:
  std::vector<double> periods_ms_;
  double first_ = -1.0, last_ = -1.0;
  long loops_ = 0;
};

}  // namespace anamorph::press
