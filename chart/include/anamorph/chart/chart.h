#pragma once
// Charts as PNG for every module (press runs, the optimiser's energy, wall
// thickness): a title, axes titled with their units, readable tick values
// (1-2-5 steps), a legend. Drawn with PLplot's cairo driver; PLplot stays
// inside chart/src.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace anamorph::chart {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

struct Axis {
  std::string title;  // e.g. "pressure"
  std::string unit;   // e.g. "bar"; the axis reads "pressure (bar)"; empty for a count
  // Fixed limits; when unset, the data's range widened to the nearest ticks.
  std::optional<double> min, max;
  std::string Label() const;
};

enum class Style {
  kLine,        // polyline through (x[i], y[i])
  kLinePoints,  // the same with a dot at every point
  kPoints,      // dots only
  kBars,        // histogram: x holds the n + 1 bin edges, y the n bin heights
};

struct Series {
  std::string label;  // the legend entry; every series has one
  std::vector<double> x, y;
  Rgb colour;
  Style style = Style::kLine;
};

// A vertical line across the plot (a target, a limit), with a legend entry.
struct Marker {
  std::string label;
  double x = 0;
  Rgb colour;
};

struct Chart {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<Marker> markers;  // the legend, one row between the title and the plot, lists series then markers
  // Names the chart (its title), the series and the rule broken: no series,
  // a series without label or points, x and y of different lengths, bar
  // edges not one more than heights, a value not finite.
  void Check() const;
};

// Major ticks first, first + step, ..., count of them; step is 1, 2 or 5
// times a power of ten and first a multiple of it. `decimals` is what the
// step needs and no more (0.0005 -> 4, 20 -> 0).
struct Ticks {
  double first = 0, step = 1;
  int count = 0;
  int decimals = 0;
  double last() const { return first + step * (count - 1); }
  std::vector<double> Values() const;
  std::string Label(int index) const { return Format(first + step * index); }
  std::string Format(double value) const;  // written with `decimals`; never "-0"
};

// The fewest-decimals ticks that cover [lo, hi] with first <= lo, last >= hi
// and at most `max_count` (>= 2) ticks. A zero span is widened around lo.
// Throws Error when lo or hi is not finite or lo > hi.
Ticks NiceTicks(double lo, double hi, int max_count);

struct RenderOptions {
  int width = 900;         // pixels; >= 200
  int panel_height = 300;  // pixels per chart; >= 120
  void Check() const;
};

// Where a chart's plot area landed in the image, for a caller (or a test)
// that wants to find a data point's pixel.
struct PanelLayout {
  double left = 0, top = 0, right = 0, bottom = 0;  // pixels, the plot area's edges
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // the data range shown
  Ticks x_ticks, y_ticks;
  double PixelX(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double PixelY(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};

// The charts stacked top to bottom, one panel each, as an 8-bit BGR image of
// width x (panel_height * charts). Throws Error when a chart fails Check() or
// PLplot's cairo driver is not installed.
cv::Mat RenderCharts(const std::vector<Chart>& charts, const RenderOptions& options = {},
                     std::vector<PanelLayout>* layouts = nullptr);

// The same written as a PNG, atomically.
void WriteChartsPng(const std::filesystem::path& path, const std::vector<Chart>& charts,
                    const RenderOptions& options = {});

}  // namespace anamorph::chart
