#include "anamorph/optics/pattern_search.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {
namespace {

class Search {
 public:
  Search(const std::vector<SearchParameter>& parameters, const std::function<double(const Eigen::VectorXd&)>& objective,
         const PatternSearchOptions& options)
      : parameters_(parameters), objective_(objective), options_(options), random_(options.seed) {}

  PatternSearchSummary Run(const double* start_value) {
    const int n = static_cast<int>(parameters_.size());
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = Clamp(i, parameters_[i].start);
    summary_.start_x = x;
    if (start_value) {
      summary_.start = *start_value;
    } else {
      summary_.start = EvaluateAll({x})[0];
    }
    summary_.best_x = x;
    summary_.best = summary_.start;
    Record(1, "start");

    Eigen::VectorXd point = x;
    double value = summary_.start;
    LocalSearch(point, value, 1.0);
    for (int kick = 0; kick < options_.kicks && Remaining() > 0; ++kick) {
      std::vector<Eigen::VectorXd> samples;
      for (int s = 0; s < std::min(options_.kick_samples, Remaining()); ++s) samples.push_back(Kicked(summary_.best_x));
      const std::vector<double> values = EvaluateAll(samples);
      const int best = ArgMin(values);
      Record(1.0, "kick (" + std::to_string(samples.size()) + " random points)");
      if (best < 0) break;
      point = samples[best];
      value = values[best];
      Consider(point, value);
      LocalSearch(point, value, 0.5);
    }
    summary_.termination = Remaining() > 0 ? "converged" : "budget";
    return summary_;
  }

 private:
  int Remaining() const { return options_.budget - summary_.evaluations; }

  double Clamp(int i, double v) const { return std::clamp(v, parameters_[i].min, parameters_[i].max); }

  std::vector<double> EvaluateAll(const std::vector<Eigen::VectorXd>& points) {
    std::vector<double> values(points.size());
    tbb::parallel_for(size_t{0}, points.size(), [&](size_t k) { values[k] = objective_(points[k]); }, tbb::simple_partitioner());
    summary_.evaluations += static_cast<int>(points.size());
    return values;
  }

  // Lowest value, ties to the lowest index; -1 when empty.
  static int ArgMin(const std::vector<double>& values) {
    int best = -1;
    for (int k = 0; k < static_cast<int>(values.size()); ++k) {
      if (best < 0 || values[k] < values[best]) best = k;
    }
    return best;
  }

  static bool Improves(double candidate, double current) {
    return candidate < current - 1e-9 * std::max(1.0, std::abs(current));
  }

  void Consider(const Eigen::VectorXd& x, double value) {
    if (Improves(value, summary_.best)) {
      summary_.best = value;
      summary_.best_x = x;
    }
  }

  // Compass search from `x` until the step falls below min_step or the budget ends.
  void LocalSearch(Eigen::VectorXd& x, double& value, double step) {
    while (step >= options_.min_step && Remaining() > 0) {
      std::vector<Eigen::VectorXd> polls;
      std::vector<std::string> moves;
      for (int i = 0; i < static_cast<int>(parameters_.size()); ++i) {
        for (const double sign : {+1.0, -1.0}) {
          Eigen::VectorXd y = x;
          y[i] = Clamp(i, x[i] + sign * step * parameters_[i].step);
          if (y[i] == x[i]) continue;
          polls.push_back(y);
          char text[96];
          std::snprintf(text, sizeof text, "%s %+.4g", parameters_[i].name.c_str(), y[i] - x[i]);
          moves.push_back(text);
        }
      }
      if (polls.empty()) break;
      if (static_cast<int>(polls.size()) > Remaining()) polls.resize(Remaining());
      const std::vector<double> values = EvaluateAll(polls);
      const int best = ArgMin(values);
      if (Improves(values[best], value)) {
        x = polls[best];
        value = values[best];
        Consider(x, value);
        Record(step, moves[best]);
      } else {
        step *= 0.5;
        Record(step, "halve step");
      }
    }
  }

  Eigen::VectorXd Kicked(const Eigen::VectorXd& x) {
    // Box-Muller on mt19937 words: the same numbers on every platform.
    const auto uniform = [&] { return (static_cast<double>(random_()) + 0.5) / 4294967296.0; };
    Eigen::VectorXd y = x;
    for (int i = 0; i < static_cast<int>(parameters_.size()); ++i) {
      const double gauss = std::sqrt(-2 * std::log(uniform())) * std::cos(2 * M_PI * uniform());
      y[i] = Clamp(i, x[i] + options_.kick_radius * parameters_[i].step * gauss);
    }
    return y;
  }

  void Record(double step, const std::string& move) {
    SearchRecord r;
    r.iteration = summary_.iterations++;
    r.evaluations = summary_.evaluations;
    r.best = summary_.best;
    r.step = step;
    r.move = move;
    summary_.history.push_back(r);
    if (options_.progress) options_.progress(r);
  }

  const std::vector<SearchParameter>& parameters_;
  const std::function<double(const Eigen::VectorXd&)>& objective_;
  const PatternSearchOptions& options_;
  std::mt19937 random_;
  PatternSearchSummary summary_;
};

}  // namespace

void PatternSearchOptions::Check() const {
  if (budget < 1) throw Error("pattern search budget = " + std::to_string(budget) + ": must be >= 1 evaluation");
  if (!(min_step > 0 && min_step <= 1)) throw Error("pattern search min_step = " + Str(min_step) + ": must be in (0, 1]");
  if (kicks < 0 || kick_samples < 1) {
    throw Error("pattern search kicks = " + std::to_string(kicks) + ", kick_samples = " + std::to_string(kick_samples) +
                ": need kicks >= 0 and kick_samples >= 1");
  }
  if (!(kick_radius > 0)) throw Error("pattern search kick_radius = " + Str(kick_radius) + ": must be > 0");
}

PatternSearchSummary PatternSearch(const std::vector<SearchParameter>& parameters,
                                   const std::function<double(const Eigen::VectorXd&)>& objective,
                                   const PatternSearchOptions& options, const double* start_value) {
  options.Check();
  for (const SearchParameter& p : parameters) {
    if (!(p.min <= p.max) || !(p.step > 0 || p.min == p.max)) {
      throw Error("search parameter \"" + p.name + "\": bounds [" + Str(p.min) + ", " + Str(p.max) + "], step " +
                  Str(p.step) + ": need min <= max and step > 0");
    }
  }
  return Search(parameters, objective, options).Run(start_value);
}

}  // namespace anamorph::optics
