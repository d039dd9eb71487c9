#pragma once
// Achieved loop rate and period jitter of a fixed-rate loop.
#include <vector>

namespace anamorph::press {

struct LoopStatsSummary {
  long loops = 0;
  double rate_hz = 0.0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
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

// Percentile (0..100) of a sample by linear interpolation; 0 for an empty one.
double Percentile(std::vector<double> values, double percent);

}  // namespace anamorph::press
