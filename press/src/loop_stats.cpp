#include "anamorph/press/loop_stats.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/statistics.h"

namespace anamorph::press {

void LoopStats::Tick(double t) {
  if (last_ >= 0.0) periods_ms_.push_back((t - last_) * 1000.0);
  if (first_ < 0.0) first_ = t;
  last_ = t;
  ++loops_;
}

LoopStatsSummary LoopStats::Summarize() const {
  LoopStatsSummary s;
  s.loops = loops_;
  if (loops_ > 1 && last_ > first_) s.rate_hz = (loops_ - 1) / (last_ - first_);
  s.p50_ms = Quantile(periods_ms_, 0.50);
  s.p99_ms = Quantile(periods_ms_, 0.99);
  s.max_ms = periods_ms_.empty() ? 0.0 : *std::max_element(periods_ms_.begin(), periods_ms_.end());
  return s;
}

}  // namespace anamorph::press
