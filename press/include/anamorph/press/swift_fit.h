#pragma once
// Fits the Swift hardening law (K, eps0, n) of the bulge model to measured
// (height, pressure) pairs on first loading, with Ceres; a weak prior keeps
// the three strongly correlated parameters near the starting material.
#include <string>
#include <vector>

#include "anamorph/press/bulge_model.h"

namespace anamorph::press {

struct BulgeSample {
  double height_mm = 0.0;
  double pressure_bar = 0.0;
};

struct SwiftFitOptions {
  double prior_weight = 0.02;   // weight of (log K, log eps0, n) staying near the prior, relative to 1 bar
  double min_pressure_bar = 0.3;  // samples below are elastic and carry no hardening information
  int max_iterations = 50;
  int max_samples = 400;        // evenly thinned above this
  void Check() const;
};

struct SwiftFitSummary {
  Material material;
  int samples = 0;
  double rms_before_bar = 0.0;
  double rms_after_bar = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string report;  // Ceres brief report
};

// Throws anamorph::Error with fewer than 3 usable samples.
SwiftFitSummary FitSwift(const std::vector<BulgeSample>& samples, const Material& prior, const Sheet& sheet,
                         const SwiftFitOptions& options = {});

}  // namespace anamorph::press
