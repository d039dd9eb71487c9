// The tick chooser: 1-2-5 steps, the range covered, no more ticks than asked,
// labels with the decimals the step needs.
#include <gtest/gtest.h>

#include <cmath>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/error.h"

namespace anamorph::chart {
namespace {

std::vector<std::string> Labels(const Ticks& t) {
  std::vector<std::string> labels;
  for (int i = 0; i < t.count; ++i) labels.push_back(t.Label(i));
  return labels;
}

TEST(NiceTicks, RoundRangesGetRoundSteps) {
  EXPECT_EQ(Labels(NiceTicks(0, 10, 6)), (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));
  EXPECT_EQ(Labels(NiceTicks(0, 10, 11)), (std::vector<std::string>{"0", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10"}));
  EXPECT_EQ(Labels(NiceTicks(0, 100, 3)), (std::vector<std::string>{"0", "50", "100"}));
}

TEST(NiceTicks, SmallValuesNeedOnlyTheirDecimals) {
  // The press plot used to print 0.0003681 and -0.4453 at its corners.
  const Ticks t = NiceTicks(-0.4453, 0.0003681, 6);
  // Step 0.1 would need 7 ticks (-0.5 .. 0.1), so 0.2.
  EXPECT_EQ(Labels(t), (std::vector<std::string>{"-0.6", "-0.4", "-0.2", "0.0", "0.2"}));
  EXPECT_EQ(t.decimals, 1);
  EXPECT_EQ(Labels(NiceTicks(0.0001, 0.00048, 5)), (std::vector<std::string>{"0.0001", "0.0002", "0.0003", "0.0004", "0.0005"}));
}

TEST(NiceTicks, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  for (double lo : {-1234.5, -3.3, 0.0, 0.017, 42.0}) {
    for (double span : {1e-3, 0.37, 1.0, 8.9, 777.0}) {
      for (int max_count : {2, 3, 5, 8, 12}) {
        const Ticks t = NiceTicks(lo, lo + span, max_count);
        const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
        EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9)
            << "step " << t.step;
        EXPECT_LE(t.count, max_count);
        EXPECT_GE(t.count, 2);
        EXPECT_LE(t.first, lo + 1e-9 * t.step) << lo << " + " << span;
        EXPECT_GE(t.last(), lo + span - 1e-9 * t.step) << lo << " + " << span;
        EXPECT_NEAR(std::remainder(t.first, t.step), 0, 1e-9 * t.step);
        // Every label distinct: the decimals are enough for the step.
        const std::vector<std::string> labels = Labels(t);
        for (size_t i = 0; i + 1 < labels.size(); ++i) EXPECT_NE(labels[i], labels[i + 1]);
      }
    }
  }
}

TEST(NiceTicks, TheFinestStepThatFits) {
  // 0..7 in at most 8 ticks: step 1 (8 ticks), not 2.
  EXPECT_EQ(NiceTicks(0, 7, 8).step, 1);
  // 0..7.5 needs 9 ticks at step 1: step 2.
  EXPECT_EQ(NiceTicks(0, 7.5, 8).step, 2);
  EXPECT_EQ(NiceTicks(0, 7.5, 8).count, 5);
}

TEST(NiceTicks, OneValueGetsARangeAroundIt) {
  const Ticks t = NiceTicks(20, 20, 5);
  EXPECT_LT(t.first, 20);
  EXPECT_GT(t.last(), 20);
  const Ticks zero = NiceTicks(0, 0, 5);
  EXPECT_LT(zero.first, 0);
  EXPECT_GT(zero.last(), 0);
}

TEST(NiceTicks, NoMinusZero) {
  const Ticks t = NiceTicks(-0.3, 0.3, 7);
  EXPECT_EQ(Labels(t), (std::vector<std::string>{"-0.3", "-0.2", "-0.1", "0.0", "0.1", "0.2", "0.3"}));
}

TEST(NiceTicks, RejectsWhatItCannotCover) {
  EXPECT_THROW(NiceTicks(std::nan(""), 1, 5), Error);
  EXPECT_THROW(NiceTicks(0, INFINITY, 5), Error);
  EXPECT_THROW(NiceTicks(2, 1, 5), Error);
  EXPECT_THROW(NiceTicks(0, 1, 1), Error);
}

}  // namespace
}  // namespace anamorph::chart
