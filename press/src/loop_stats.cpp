#include "anamorph/press/loop_stats.h"

#include <algorithm>
#include <cmath>

namespace anamorph::press {

void LoopStats::Tick(double t) {
  if (last_ >= 0.0) periods_ms_.push_back((t - last_) * 1000.0);
  if (first_ < 0.0) first_ = t;
  last_ = t;
  ++loops_;
}

double Percentile(std::vector<double> v, double percent) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(percent, 0.0, 100.0) / 100.0 * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t k = std::min(i + 1, v.size() - 1);
  return v[i] + (v[k] - v[i]) * (pos - i);
}

LoopStatsSummary LoopStats::Summarize() const {
  LoopStatsSummary s;
  s.loops = loops_;
  if (loops_ > 1 && last_ > first_) s.rate_hz = (loops_ - 1) / (last_ - first_);
  s.p50_ms = Percentile(periods_ms_, 50.0);
  s.p99_ms = Percentile(periods_ms_, 99.0);
  s.max_ms = periods_ms_.empty() ? 0.0 : *std::max_element(periods_ms_.begin(), periods_ms_.end());
  return s;
}

}  // namespace anamorph::press
