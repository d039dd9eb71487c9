// The optimiser's chart: one curve per search phase, in its own colour, the
// later phase to the right of and below the earlier one (E falls).
#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/optics/view_images.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

struct Centre {
  double x = 0, y = 0;
  int count = 0;
};

// Where the pixels of an RGB colour lie, outside the legend in the top right corner.
Centre CentreOf(const cv::Mat& image, int r, int g, int b) {
  Centre c;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (y < 100 && x > image.cols - 200) continue;
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - r) > 25 || std::abs(p[1] - g) > 25 || std::abs(p[0] - b) > 25) continue;
      c.x += x, c.y += y, ++c.count;
    }
  }
  if (c.count) c.x /= c.count, c.y /= c.count;
  return c;
}

TEST(EnergyPlot, OneCurvePerPhase) {
  const auto dir = test_support::EmptyOutputDir("optics", "energy_plot");
  const std::vector<EnergyCurve> curves = {{"delta, mu", {{0, 900}, {1, 850}, {2, 800}, {3, 760}}},
                                           {"eye", {{4, 700}, {5, 600}, {6, 560}, {7, 516}}}};
  WriteEnergyPlotPng(dir / "optimize_plot.png", curves, 640, 400);
  const cv::Mat image = ReadColourImage(dir / "optimize_plot.png");
  ASSERT_EQ(image.cols, 640);
  ASSERT_EQ(image.rows, 400);
  const Centre first = CentreOf(image, 30, 120, 200), second = CentreOf(image, 210, 40, 40);
  ASSERT_GT(first.count, 100);
  ASSERT_GT(second.count, 100);
  EXPECT_GT(second.x, first.x + 150);  // iterations 4..7 right of 0..3
  EXPECT_GT(second.y, first.y + 20);   // lower E lower on the chart
}

TEST(EnergyPlot, RefusesAnEmptyCurve) {
  const auto dir = test_support::EmptyOutputDir("optics", "energy_plot_empty");
  EXPECT_THROW(WriteEnergyPlotPng(dir / "p.png", {{"eye", {}}}), Error);
  EXPECT_THROW(WriteEnergyPlotPng(dir / "p.png", {}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "p.png"));
}

}  // namespace
}  // namespace anamorph::optics
