#pragma once
// Order statistics of a sample, by selection (nth_element) rather than a full sort.
#include <vector>

namespace anamorph {

// The q-quantile as an order statistic: the element of rank floor(q (n - 1)),
// q in [0, 1]. 0 for an empty sample.
double Quantile(std::vector<double> values, double q);

// The upper median: the element of rank n / 2 (the middle one for odd n).
// 0 for an empty sample.
double Median(std::vector<double> values);

// The textbook median: the middle element, or the mean of the two middle
// ones for even n (unbiased where a handful of samples set a scale). 0 for an
// empty sample.
double MidpointMedian(std::vector<double> values);

}  // namespace anamorph
