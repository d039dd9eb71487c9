// The pattern search on functions whose minima are known.
#include "anamorph/optics/pattern_search.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {
namespace {

std::vector<SearchParameter> Square(double start_x, double start_y) {
  return {{"x", -1, 1, start_x, 0.5}, {"y", -1, 1, start_y, 0.5}};
}

TEST(PatternSearch, FindsTheMinimumOfAQuadraticWithinItsBudget) {
  std::atomic<int> calls{0};
  const auto f = [&](const Eigen::VectorXd& x) {
    ++calls;
    return std::pow(x[0] - 0.3, 2) + 10 * std::pow(x[1] + 0.7, 2);
  };
  PatternSearchOptions options;
  options.budget = 300;
  options.min_step = 1.0 / 1024;
  options.kicks = 0;
  const PatternSearchSummary s = PatternSearch(Square(-0.9, 0.9), f, options);
  EXPECT_NEAR(s.best_x[0], 0.3, 2e-3);
  EXPECT_NEAR(s.best_x[1], -0.7, 2e-3);
  EXPECT_LT(s.best, 1e-4);
  EXPECT_EQ(s.evaluations, calls.load());
  EXPECT_LE(s.evaluations, options.budget);
  EXPECT_EQ(s.termination, "converged");
  // The history's best never rises.
  for (size_t k = 1; k < s.history.size(); ++k) EXPECT_LE(s.history[k].best, s.history[k - 1].best);
}

TEST(PatternSearch, StopsAtTheBoundWhenTheMinimumLiesOutside) {
  const auto f = [](const Eigen::VectorXd& x) { return std::pow(x[0] - 3, 2) + std::pow(x[1], 2); };
  PatternSearchOptions options;
  options.kicks = 0;
  const PatternSearchSummary s = PatternSearch(Square(0, 0.5), f, options);
  EXPECT_DOUBLE_EQ(s.best_x[0], 1.0);
  EXPECT_NEAR(s.best_x[1], 0.0, 0.02);
}

TEST(PatternSearch, EndsWhenTheBudgetIsSpent) {
  const auto f = [](const Eigen::VectorXd& x) { return std::pow(x[0] - 0.123, 2) + std::pow(x[1] - 0.456, 2); };
  PatternSearchOptions options;
  options.budget = 9;
  const PatternSearchSummary s = PatternSearch(Square(-1, -1), f, options);
  EXPECT_EQ(s.evaluations, 9);
  EXPECT_EQ(s.termination, "budget");
}

// A shallow well at x = -1 and a deep one at x = 2: compass search started
// in the shallow one stays there; the random kicks find the deep one.
double TwoWells(const Eigen::VectorXd& x) {
  return std::min(std::pow(x[0] + 1, 2) - 1, 3 * std::pow(x[0] - 2, 2) - 4);
}

TEST(PatternSearch, RandomKicksLeaveALocalMinimum) {
  const std::vector<SearchParameter> p = {{"x", -4, 4, -1.2, 0.25}};
  PatternSearchOptions greedy;
  greedy.kicks = 0;
  const PatternSearchSummary stuck = PatternSearch(p, TwoWells, greedy);
  EXPECT_NEAR(stuck.best_x[0], -1, 0.05);

  PatternSearchOptions kicked;
  kicked.kicks = 6;
  kicked.kick_radius = 8;  // standard deviation 2: the other well is 1.5 deviations away
  const PatternSearchSummary escaped = PatternSearch(p, TwoWells, kicked);
  EXPECT_NEAR(escaped.best_x[0], 2, 0.05);
  EXPECT_NEAR(escaped.best, -4, 0.01);
}

TEST(PatternSearch, IsDeterministicForASeed) {
  const std::vector<SearchParameter> p = {{"x", -4, 4, -1.2, 0.25}, {"y", -1, 1, 0.3, 0.5}};
  const auto f = [](const Eigen::VectorXd& x) { return TwoWells(x) + std::pow(x[1] - 0.1, 2); };
  PatternSearchOptions options;
  options.kick_radius = 4;
  const PatternSearchSummary a = PatternSearch(p, f, options), b = PatternSearch(p, f, options);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].best, b.history[k].best);
    EXPECT_EQ(a.history[k].move, b.history[k].move);
  }
  EXPECT_EQ(a.best_x, b.best_x);
}

TEST(PatternSearch, BadOptionsAreRefused) {
  PatternSearchOptions options;
  options.budget = 0;
  EXPECT_THROW(PatternSearch(Square(0, 0), TwoWells, options), Error);
  const std::vector<SearchParameter> inverted = {{"x", 1, -1, 0, 0.5}};
  try {
    PatternSearch(inverted, TwoWells, {});
    FAIL() << "inverted bounds accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"x\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::optics
