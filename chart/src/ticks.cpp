#include <cmath>
#include <cstdio>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/error.h"

namespace anamorph::chart {

std::vector<double> Ticks::Values() const {
  std::vector<double> values;
  for (int i = 0; i < count; ++i) values.push_back(first + step * i);
  return values;
}

std::string Ticks::Format(double value) const {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  std::string label = text;
  // A value that rounds to zero reads 0, not -0.
  if (label.find_first_not_of("-0.") == std::string::npos && label[0] == '-') label.erase(0, 1);
  return label;
}

Ticks NiceTicks(double lo, double hi, int max_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi))
    throw Error("chart ticks: range [" + Str(lo) + ", " + Str(hi) + "]: both ends must be finite numbers");
  if (lo > hi) throw Error("chart ticks: range [" + Str(lo) + ", " + Str(hi) + "]: the low end must not exceed the high end");
  if (max_count < 2) throw Error("chart ticks: max_count = " + std::to_string(max_count) + ": must be >= 2");
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {  // one value: a range around it
    const double pad = lo == 0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  // From a step certainly too small upwards: the first that needs few enough ticks.
  int exponent = static_cast<int>(std::floor(std::log10((hi - lo) / max_count))) - 1;
  for (;; ++exponent) {
    for (const int mantissa : {1, 2, 5}) {
      // 10^-e divided rather than 10^e multiplied: 0.1, 0.2, 0.5 come out as written.
      const double step = exponent >= 0 ? mantissa * std::pow(10.0, exponent) : mantissa / std::pow(10.0, -exponent);
      const double first_index = std::floor(lo / step + 1e-9), last_index = std::ceil(hi / step - 1e-9);
      const int count = static_cast<int>(last_index - first_index) + 1;
      if (count <= max_count) {
        Ticks ticks;
        ticks.step = step;
        ticks.first = first_index * step;
        ticks.count = std::max(count, 2);
        ticks.decimals = std::min(15, std::max(0, -exponent));
        return ticks;
      }
    }
  }
}

}  // namespace anamorph::chart
