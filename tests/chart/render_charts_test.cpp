// Charts drawn by PLplot: the image has the size asked for, and the data is
// drawn where the layout says its values are.
#include <gtest/gtest.h>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "test_support.h"

namespace anamorph::chart {
namespace {

bool IsColour(const cv::Vec3b& bgr, Rgb c) {
  return std::abs(bgr[2] - c.r) < 40 && std::abs(bgr[1] - c.g) < 40 && std::abs(bgr[0] - c.b) < 40;
}

constexpr Rgb kRed{230, 20, 20}, kBlue{20, 20, 230}, kGreen{20, 170, 20};

Chart LineChart() {
  Chart c;
  c.title = "a line at 5";
  c.x = {"time", "s", {}, {}};
  c.y = {"pressure", "bar", {}, {}};
  c.series.push_back({"level", {0, 2.5, 5, 7.5, 10}, {5, 5, 5, 5, 5}, kRed, Style::kLine});
  c.series.push_back({"points", {2, 8}, {8, 2}, kBlue, Style::kPoints});
  return c;
}

TEST(RenderCharts, TheLineIsWhereItsValueIs) {
  std::vector<PanelLayout> layouts;
  const cv::Mat image = RenderCharts({LineChart()}, {640, 400}, &layouts);
  ASSERT_EQ(image.cols, 640);
  ASSERT_EQ(image.rows, 400);
  ASSERT_EQ(layouts.size(), 1u);
  const PanelLayout& l = layouts[0];
  EXPECT_EQ(l.x_min, 0);
  EXPECT_EQ(l.x_max, 10);
  EXPECT_LT(l.y_min, 2);  // room around the points
  EXPECT_GT(l.y_max, 8);
  const int row = static_cast<int>(std::lround(l.PixelY(5)));
  ASSERT_GT(row, 10);
  // Every column between x = 1 and x = 9 is red within two pixels of y = 5, and red nowhere else.
  int columns = 0, stray = 0;
  for (int x = static_cast<int>(l.PixelX(1)); x <= static_cast<int>(l.PixelX(9)); ++x) {
    bool on_row = false;
    for (int y = 0; y < image.rows; ++y) {
      if (!IsColour(image.at<cv::Vec3b>(y, x), kRed)) continue;
      if (std::abs(y - row) <= 2) {
        on_row = true;
      } else if (y > l.top) {
        ++stray;  // red in the plot away from the line (the legend's sample is above the plot)
      }
    }
    columns += on_row;
  }
  EXPECT_EQ(columns, static_cast<int>(l.PixelX(9)) - static_cast<int>(l.PixelX(1)) + 1);
  EXPECT_EQ(stray, 0);
  // A blue dot at (2, 8).
  int blue = 0;
  for (int dy = -4; dy <= 4; ++dy)
    for (int dx = -4; dx <= 4; ++dx)
      blue += IsColour(image.at<cv::Vec3b>(static_cast<int>(l.PixelY(8)) + dy, static_cast<int>(l.PixelX(2)) + dx), kBlue);
  EXPECT_GT(blue, 20);
}

TEST(RenderCharts, PanelsStackAndBarsStandOnZero) {
  Chart bars;
  bars.title = "histogram";
  bars.x = {"wall thickness", "mm", {}, {}};
  bars.y = {"samples", "", {}, {}};
  bars.series.push_back({"walls", {0, 1, 2, 3}, {10, 30, 20}, kGreen, Style::kBars});
  std::vector<PanelLayout> layouts;
  const cv::Mat image = RenderCharts({LineChart(), bars}, {700, 300}, &layouts);
  ASSERT_EQ(image.rows, 600);
  ASSERT_EQ(layouts.size(), 2u);
  const PanelLayout& l = layouts[1];
  EXPECT_GE(l.top, 300);
  EXPECT_EQ(l.y_min, 0);
  EXPECT_GE(l.y_max, 30);
  // The middle bar (1..2 mm, 30 samples): green up to y = 30 at x = 1.5, not above (low down the
  // axis's tick marks are drawn over it).
  const int x = static_cast<int>(l.PixelX(1.5));
  for (double v : {5.0, 10.0, 20.0, 28.0}) EXPECT_TRUE(IsColour(image.at<cv::Vec3b>(static_cast<int>(l.PixelY(v)), x), kGreen)) << v;
  ASSERT_GT(l.y_max, 32);  // 30 padded to the next tick
  EXPECT_FALSE(IsColour(image.at<cv::Vec3b>(static_cast<int>(l.PixelY(32)), x), kGreen));
  // The first bar's top is at 10.
  const int x0 = static_cast<int>(l.PixelX(0.5));
  EXPECT_TRUE(IsColour(image.at<cv::Vec3b>(static_cast<int>(l.PixelY(8)), x0), kGreen));
  EXPECT_FALSE(IsColour(image.at<cv::Vec3b>(static_cast<int>(l.PixelY(12)), x0), kGreen));
}

TEST(RenderCharts, TicksFitTheirAxis) {
  std::vector<PanelLayout> layouts;
  Chart c = LineChart();
  c.series[0].x = {0, 0.0003681};
  c.series[0].y = {-0.4453, 12345.6};
  c.series.pop_back();
  RenderCharts({c}, {300, 200}, &layouts);
  const PanelLayout& l = layouts[0];
  // Narrow panel: few x ticks, each label with at most the decimals its step needs.
  EXPECT_LE(l.x_ticks.count, 4);
  EXPECT_LE(l.x_ticks.Label(l.x_ticks.count - 1).size(), 6u);
  EXPECT_EQ(l.y_ticks.decimals, 0);
}

TEST(RenderCharts, WritesAPng) {
  const auto dir = test_support::EmptyOutputDir("chart", "write");
  WriteChartsPng(dir / "c.png", {LineChart()}, {500, 250});
  const cv::Mat back = ReadColourImage(dir / "c.png");
  EXPECT_EQ(back.cols, 500);
  EXPECT_EQ(back.rows, 250);
}

TEST(RenderCharts, RejectsChartsThatSayNothing) {
  Chart c = LineChart();
  c.x.title.clear();
  EXPECT_THROW(RenderCharts({c}), Error);
  c = LineChart();
  c.series[0].label.clear();
  EXPECT_THROW(RenderCharts({c}), Error);
  c = LineChart();
  c.series[0].y.pop_back();
  EXPECT_THROW(RenderCharts({c}), Error);
  c = LineChart();
  c.series[0].y[1] = std::nan("");
  EXPECT_THROW(RenderCharts({c}), Error);
  EXPECT_THROW(RenderCharts({}), Error);
  EXPECT_THROW(RenderCharts({LineChart()}, {100, 300}), Error);
}

}  // namespace
}  // namespace anamorph::chart
