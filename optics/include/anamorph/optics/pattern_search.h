#pragma once
// Bounded compass (pattern) search with random kicks: poll +-step along
// every parameter, move to the best neighbour that improves, halve the step
// when none does; once the step is small, sample a few random points around
// the best one and search again from the best of them, so a local minimum
// can be left. Each poll is evaluated in parallel; results depend only on
// the objective and the seed, not on timing.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace anamorph::optics {

struct SearchParameter {
  std::string name;
  double min = 0, max = 0;  // bounds; min == max fixes the parameter
  double start = 0;         // clamped into the bounds
  double step = 0;          // first poll distance (> 0 unless fixed)
};

struct SearchRecord {
  int iteration = 0;
  int evaluations = 0;  // so far
  double best = 0;      // best value so far
  double step = 1;      // current poll distance, in units of each parameter's step
  std::string move;     // e.g. "delta +0.125", "kick", "halve step", "start"
};

struct PatternSearchOptions {
  int budget = 200;                // evaluations, including the start point
  int seed = 1;
  double min_step = 1.0 / 32;      // converged below this fraction of the first step
  int kicks = 4;                   // random restarts once converged (0: plain compass search)
  int kick_samples = 4;            // points sampled per kick
  double kick_radius = 1.0;        // standard deviation of a kick, in units of each parameter's step
  std::function<void(const SearchRecord&)> progress;  // called after every iteration
  void Check() const;
};

struct PatternSearchSummary {
  Eigen::VectorXd best_x, start_x;
  double best = 0, start = 0;
  int evaluations = 0, iterations = 0;
  std::vector<SearchRecord> history;
  std::string termination;  // "converged" or "budget"
};

// Minimises `objective` (called concurrently from several threads; must be
// thread-safe and deterministic). `start_value`, when given, is the value at
// the start point and saves one evaluation.
PatternSearchSummary PatternSearch(const std::vector<SearchParameter>& parameters,
                                   const std::function<double(const Eigen::VectorXd&)>& objective,
                                   const PatternSearchOptions& options, const double* start_value = nullptr);

}  // namespace anamorph::optics
