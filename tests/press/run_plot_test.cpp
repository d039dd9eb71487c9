// The run's chart: three panels, each with its own data in its own colour,
// and pressure and height rising left to right as they did in the run.
#include "anamorph/press/run_plot.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/image_file.h"
#include "test_support.h"

namespace anamorph::press {
namespace {

struct Bgr {
  int b, g, r;
};
constexpr Bgr kRunBlue{200, 90, 40}, kHeightGreen{60, 140, 30}, kPriorGrey{150, 150, 150}, kRefitRed{40, 50, 210};

bool Is(const cv::Vec3b& p, Bgr c) {
  return std::abs(p[0] - c.b) <= 25 && std::abs(p[1] - c.g) <= 25 && std::abs(p[2] - c.r) <= 25;
}

// Pixels of `colour` in the panel of rows [top, top + 300).
int Count(const cv::Mat& image, int top, Bgr c) {
  int n = 0;
  for (int y = top; y < top + 300; ++y)
    for (int x = 0; x < image.cols; ++x) n += Is(image.at<cv::Vec3b>(y, x), c);
  return n;
}

// The mean row of `colour` in column x of the panel (clear of the legend at the top left).
double Row(const cv::Mat& image, int top, int x, Bgr c) {
  double sum = 0;
  int n = 0;
  for (int y = top; y < top + 300; ++y)
    if (Is(image.at<cv::Vec3b>(y, x), c)) sum += y, ++n;
  return n ? sum / n : -1;
}

TEST(RunPlot, ThreePanelsWithTheirData) {
  std::vector<LogRow> rows;
  for (int i = 0; i <= 200; ++i) {
    LogRow r;
    r.t_s = i * 0.05;
    r.pressure_bar = 2.0 * r.t_s;
    r.height_mm = 3.0 * r.t_s;
    rows.push_back(r);
  }
  const Sheet sheet{500.0, 1.0};
  const BulgeModel prior(Stainless304(), sheet);
  Material strong = Stainless304();
  strong.k_mpa *= 1.3;
  const BulgeModel refit(strong, sheet);
  const auto dir = test_support::EmptyOutputDir("press", "run_plot");
  WriteRunPlot(dir / "run.png", rows, prior, &refit, 30.0);
  const cv::Mat image = ReadColourImage(dir / "run.png");
  ASSERT_EQ(image.cols, 900);
  ASSERT_EQ(image.rows, 900);
  // Pressure against time: the run's line, rising to the right.
  EXPECT_GT(Count(image, 0, kRunBlue), 500);
  EXPECT_GT(Row(image, 0, 250, kRunBlue), 0);
  EXPECT_LT(Row(image, 0, 800, kRunBlue), Row(image, 0, 250, kRunBlue) - 80);
  EXPECT_EQ(Count(image, 0, kHeightGreen), 0);
  // Height against time: green, and no pressure line.
  EXPECT_GT(Count(image, 300, kHeightGreen), 500);
  EXPECT_GT(Row(image, 300, 250, kHeightGreen), 0);
  EXPECT_LT(Row(image, 300, 800, kHeightGreen), Row(image, 300, 250, kHeightGreen) - 80);
  EXPECT_EQ(Count(image, 300, kRunBlue), 0);
  // Pressure against height: the run, the prior model and the refit.
  EXPECT_GT(Count(image, 600, kRunBlue), 300);
  EXPECT_GT(Count(image, 600, kPriorGrey), 300);
  EXPECT_GT(Count(image, 600, kRefitRed), 300);
}

}  // namespace
}  // namespace anamorph::press
