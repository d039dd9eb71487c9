#include "anamorph/mesh/statistics.h"

#include <gtest/gtest.h>

#include <vector>

#include "anamorph/mesh/error.h"

namespace anamorph {
namespace {

TEST(StatisticsTest, QuantileTakesTheRankFloorOfQTimesNMinusOne) {
  const std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 3);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.95), 4);  // rank floor(0.95 * 4) = 3
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 5);
  EXPECT_DOUBLE_EQ(Quantile({}, 0.5), 0);
}

TEST(StatisticsTest, MedianOfAnEvenCountIsTheUpperMiddle) {
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 3);
  EXPECT_DOUBLE_EQ(Median({7}), 7);
}

TEST(StatisticsTest, MidpointMedianOfAnEvenCountIsTheMeanOfTheMiddleTwo) {
  EXPECT_DOUBLE_EQ(MidpointMedian({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(MidpointMedian({9, 1, 5}), 5);
  EXPECT_DOUBLE_EQ(MidpointMedian({}), 0);
}

TEST(StatisticsTest, NumbersInMessages) {
  EXPECT_EQ(Fixed(0.25, 1), "0.2");  // round half to even, as printf does
  EXPECT_EQ(Fixed(-3.14159, 3), "-3.142");
  EXPECT_EQ(Percent(0.2534), "25.3 %");
  EXPECT_EQ(Str(1e20), "1e+20");
}

}  // namespace
}  // namespace anamorph
