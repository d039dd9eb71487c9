#include "anamorph/mesh/statistics.h"

#include <algorithm>
#include <cstddef>

namespace anamorph {
namespace {

double ElementOfRank(std::vector<double>& values, std::size_t rank) {
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return values[rank];
}

}  // namespace

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  return ElementOfRank(values, static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (values.size() - 1)));
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  return ElementOfRank(values, values.size() / 2);
}

double MidpointMedian(std::vector<double> values) {
  if (values.empty()) return 0;
  const std::size_t n = values.size();
  const double upper = ElementOfRank(values, n / 2);
  if (n % 2) return upper;
  // After nth_element the lower middle is the largest of the elements before it.
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n / 2)));
}

}  // namespace anamorph
