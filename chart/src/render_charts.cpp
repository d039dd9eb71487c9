// The charts drawn with PLplot's memcairo device into an RGBA buffer, which
// becomes a BGR cv::Mat (written by mesh/image_file like every other PNG).
#include <plplot/plplot.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::chart {
namespace {

constexpr const char* kDevice = "memcairo";
// Colour map 0: the background, the ink of axes and text, the grid; series after them.
constexpr PLINT kBackground = 0, kInk = 1, kGrid = 2, kFirstSeries = 3;
// Pixels between neighbouring tick labels, at the least.
constexpr double kLabelGapPx = 16;
// Text height in pixels, the same in a narrow chart as in a wide one.
constexpr double kCharPx = 12;
constexpr double kDotScale = 1.8;  // a data point's dot, in text heights

// PLplot reads '#' as the start of an escape sequence.
std::string PlText(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '#' ? std::string("##") : std::string(1, c);
  return out;
}

void RequireDevice() {
  std::vector<const char*> menus(128), names(128);
  const char** menu_list = menus.data();
  const char** name_list = names.data();
  int count = 128;
  plgDevs(&menu_list, &name_list, &count);
  for (int i = 0; i < count; ++i)
    if (std::strcmp(name_list[i], kDevice) == 0) return;
  throw Error("charts: PLplot has no \"memcairo\" device: install Debian's plplot-driver-cairo (scripts/setup.sh does)");
}

struct Range {
  double lo = 1e300, hi = -1e300;
  void Add(double v) { lo = std::min(lo, v); hi = std::max(hi, v); }
};

// The data range of one axis widened to ticks that fit `length_px` without
// their labels touching (each label `label_px(ticks)` wide along the axis).
// `pad`: a little room, so a point at an extreme is not drawn on the frame
// (zero stays the edge it is).
template <typename LabelLength>
Ticks FitTicks(const Axis& axis, Range data, bool pad, double length_px, LabelLength label_px) {
  if (axis.min) data.lo = *axis.min;
  if (axis.max) data.hi = *axis.max;
  if (data.lo > data.hi) data = {0, 1};
  const double room = pad ? 0.03 * (data.hi - data.lo) : 0.0;
  if (!axis.min && data.lo != 0) data.lo -= room;
  if (!axis.max && data.hi != 0) data.hi += room;
  for (int max_count = std::max(2, static_cast<int>(length_px / 30));; --max_count) {
    Ticks ticks = NiceTicks(data.lo, data.hi, max_count);
    if (axis.min || axis.max) {  // fixed limits: the ticks inside them
      const double lo = axis.min.value_or(ticks.first), hi = axis.max.value_or(ticks.last());
      const double first = std::ceil(lo / ticks.step - 1e-9) * ticks.step;
      ticks.count = static_cast<int>(std::floor((hi - first) / ticks.step + 1e-9)) + 1;
      ticks.first = first;
    }
    const double shown = axis.max.value_or(ticks.last()) - axis.min.value_or(ticks.first);
    const double spacing = ticks.step / shown * length_px;
    if (max_count == 2 || spacing >= label_px(ticks) + kLabelGapPx) return ticks;
  }
}

int LongestLabel(const Ticks& ticks) {
  size_t n = 0;
  for (int i = 0; i < ticks.count; ++i) n = std::max(n, ticks.Label(i).size());
  return static_cast<int>(n);
}

struct LabelData {
  const Ticks* x;
  const Ticks* y;
};

void LabelTick(PLINT axis, PLFLT value, char* label, PLINT length, PLPointer data) {
  const auto* d = static_cast<const LabelData*>(data);
  const Ticks& t = axis == PL_X_AXIS ? *d->x : *d->y;
  std::snprintf(label, static_cast<size_t>(length), "%s", t.Format(value).c_str());
}

void DrawSeries(const Series& s, PLINT colour, double y_floor) {
  plcol0(colour);
  plwidth(2.0);
  if (s.style == Style::kBars) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      PLFLT xs[4] = {s.x[i], s.x[i + 1], s.x[i + 1], s.x[i]}, ys[4] = {y_floor, y_floor, s.y[i], s.y[i]};
      plfill(4, xs, ys);
    }
    plcol0(kBackground);  // thin gaps between the bars
    plwidth(1.0);
    for (size_t i = 1; i + 1 < s.x.size(); ++i) {
      PLFLT xs[2] = {s.x[i], s.x[i]}, ys[2] = {y_floor, std::max(s.y[i - 1], s.y[i])};
      plline(2, xs, ys);
    }
    return;
  }
  const PLINT n = static_cast<PLINT>(s.x.size());
  if (s.style != Style::kPoints && n >= 2) plline(n, s.x.data(), s.y.data());
  if (s.style != Style::kLine || n == 1) {
    plschr(0, kDotScale);
    plstring(n, s.x.data(), s.y.data(), "•");
    plschr(0, 1.0);
  }
}

void DrawLegend(const Chart& chart) {
  std::vector<PLINT> opts, text_colours, box_colours, box_patterns, line_colours, line_styles, symbol_colours,
      symbol_numbers;
  std::vector<PLFLT> box_scales, box_widths, line_widths, symbol_scales;
  std::vector<std::string> texts;
  auto add = [&](const std::string& label, PLINT colour, PLINT opt) {
    opts.push_back(opt);
    texts.push_back(PlText(label));
    text_colours.push_back(kInk);
    box_colours.push_back(colour);
    box_patterns.push_back(0);
    box_scales.push_back(0.8);
    box_widths.push_back(1);
    line_colours.push_back(colour);
    line_styles.push_back(1);
    line_widths.push_back(2);
    symbol_colours.push_back(colour);
    symbol_scales.push_back(kDotScale);
    symbol_numbers.push_back(1);
  };
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Style style = chart.series[i].style;
    const PLINT opt = style == Style::kBars      ? PL_LEGEND_COLOR_BOX
                      : style == Style::kPoints  ? PL_LEGEND_SYMBOL
                      : style == Style::kLine    ? PL_LEGEND_LINE
                                                 : PL_LEGEND_LINE | PL_LEGEND_SYMBOL;
    add(chart.series[i].label, kFirstSeries + static_cast<PLINT>(i), opt);
  }
  for (size_t i = 0; i < chart.markers.size(); ++i)
    add(chart.markers[i].label, kFirstSeries + static_cast<PLINT>(chart.series.size() + i), PL_LEGEND_LINE);
  std::vector<const char*> text_ptrs, symbols(texts.size(), "•");
  for (const std::string& t : texts) text_ptrs.push_back(t.c_str());
  // One row above the plot, under the title: it never hides data.
  const PLINT position = PL_POSITION_OUTSIDE | PL_POSITION_TOP | PL_POSITION_VIEWPORT;
  const PLINT entries = static_cast<PLINT>(texts.size());
  PLFLT width = 0, height = 0;
  pllegend(&width, &height, PL_LEGEND_ROW_MAJOR, position, 0.0, 0.01, 0.05, kBackground, kGrid, 1, 1, entries, entries,
           opts.data(), 0.6, 0.85, 1.6, 0.0, text_colours.data(),
           text_ptrs.data(), box_colours.data(), box_patterns.data(), box_scales.data(), box_widths.data(),
           line_colours.data(), line_styles.data(), line_widths.data(), symbol_colours.data(), symbol_scales.data(),
           symbol_numbers.data(), symbols.data());
}

PanelLayout DrawPanel(const Chart& chart, int width, int height, int panel_top, int panel_height, double char_px) {
  Range xr, yr;
  bool bars = false;
  for (const Series& s : chart.series) {
    for (double v : s.x) xr.Add(v);
    for (double v : s.y) yr.Add(v);
    bars = bars || s.style == Style::kBars;
  }
  for (const Marker& m : chart.markers) xr.Add(m.x);
  if (bars) yr.Add(0);  // bars stand on zero
  const double digit_px = 0.8 * char_px;  // DejaVu Sans digits, with room to spare
  PanelLayout layout;
  layout.top = panel_top + 4.2 * char_px;  // the title, and the legend's row under it
  layout.bottom = panel_top + panel_height - 3.8 * char_px;
  layout.y_ticks = FitTicks(chart.y, yr, true, layout.bottom - layout.top, [&](const Ticks&) { return char_px; });
  const double y_label_px = LongestLabel(layout.y_ticks) * digit_px;
  layout.left = y_label_px + 3.4 * char_px;
  // The last x label is centred on the right edge: room for its half.
  auto x_ticks_for = [&](double right) {
    return FitTicks(chart.x, xr, false, right - layout.left, [&](const Ticks& t) { return LongestLabel(t) * digit_px; });
  };
  layout.right = width - 1.6 * char_px;
  layout.x_ticks = x_ticks_for(layout.right);
  const double half_last = 0.5 * layout.x_ticks.Label(layout.x_ticks.count - 1).size() * digit_px + 4;
  if (width - layout.right < half_last) {
    layout.right = width - half_last;
    layout.x_ticks = x_ticks_for(layout.right);
  }
  layout.x_min = chart.x.min.value_or(layout.x_ticks.first);
  layout.x_max = chart.x.max.value_or(layout.x_ticks.last());
  layout.y_min = chart.y.min.value_or(layout.y_ticks.first);
  layout.y_max = chart.y.max.value_or(layout.y_ticks.last());

  plvpor(layout.left / width, layout.right / width, 1 - layout.bottom / height, 1 - layout.top / height);
  plwind(layout.x_min, layout.x_max, layout.y_min, layout.y_max);
  plcol0(kGrid);
  plwidth(1.0);
  plbox("g", layout.x_ticks.step, 0, "g", layout.y_ticks.step, 0);
  for (size_t i = 0; i < chart.series.size(); ++i)
    DrawSeries(chart.series[i], kFirstSeries + static_cast<PLINT>(i), std::max(layout.y_min, 0.0));
  for (size_t i = 0; i < chart.markers.size(); ++i) {
    plcol0(kFirstSeries + static_cast<PLINT>(chart.series.size() + i));
    plwidth(2.0);
    PLFLT xs[2] = {chart.markers[i].x, chart.markers[i].x}, ys[2] = {layout.y_min, layout.y_max};
    plline(2, xs, ys);
  }
  LabelData labels{&layout.x_ticks, &layout.y_ticks};
  plslabelfunc(LabelTick, &labels);
  plcol0(kInk);
  plwidth(1.0);
  plbox("bcnsto", layout.x_ticks.step, 0, "bcnstvo", layout.y_ticks.step, 0);
  plslabelfunc(nullptr, nullptr);
  plmtex("t", 2.6, 0.5, 0.5, PlText(chart.title).c_str());
  plmtex("b", 3.0, 0.5, 0.5, PlText(chart.x.Label()).c_str());
  plmtex("l", (y_label_px + 2.0 * char_px) / char_px, 0.5, 0.5, PlText(chart.y.Label()).c_str());
  DrawLegend(chart);
  return layout;
}

std::mutex plplot_mutex;  // PLplot keeps its state in globals

}  // namespace

cv::Mat RenderCharts(const std::vector<Chart>& charts, const RenderOptions& options, std::vector<PanelLayout>* layouts) {
  options.Check();
  if (charts.empty()) throw Error("charts: nothing to draw: give at least one chart");
  for (const Chart& c : charts) c.Check();
  const int width = options.width, height = options.panel_height * static_cast<int>(charts.size());
  std::vector<unsigned char> rgba(static_cast<size_t>(width) * height * 4, 255);
  std::vector<PanelLayout> drawn;
  {
    std::lock_guard<std::mutex> lock(plplot_mutex);
    RequireDevice();
    PLINT stream = 0;
    plmkstrm(&stream);
    plsdev(kDevice);
    plsmema(width, height, rgba.data());
    size_t colours = kFirstSeries;
    for (const Chart& c : charts) colours = std::max(colours, kFirstSeries + c.series.size() + c.markers.size());
    plscmap0n(static_cast<PLINT>(colours));
    plinit();
    plscol0(kBackground, 255, 255, 255);
    plscol0(kInk, 40, 40, 40);
    plscol0(kGrid, 222, 222, 222);
    pladv(0);
    PLFLT x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    plgspa(&x0, &x1, &y0, &y1);  // the page in mm
    plschr(kCharPx * (x1 - x0) / width, 1.0);
    const double char_px = kCharPx;
    for (size_t i = 0; i < charts.size(); ++i) {
      const Chart& c = charts[i];
      for (size_t k = 0; k < c.series.size(); ++k)
        plscol0(kFirstSeries + static_cast<PLINT>(k), c.series[k].colour.r, c.series[k].colour.g, c.series[k].colour.b);
      for (size_t k = 0; k < c.markers.size(); ++k)
        plscol0(kFirstSeries + static_cast<PLINT>(c.series.size() + k), c.markers[k].colour.r, c.markers[k].colour.g,
                c.markers[k].colour.b);
      drawn.push_back(DrawPanel(c, width, height, static_cast<int>(i) * options.panel_height, options.panel_height, char_px));
    }
    plend1();
  }
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const unsigned char* p = &rgba[(static_cast<size_t>(y) * width + x) * 4];
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(p[2], p[1], p[0]);
    }
  }
  if (layouts) *layouts = std::move(drawn);
  return image;
}

void WriteChartsPng(const std::filesystem::path& path, const std::vector<Chart>& charts, const RenderOptions& options) {
  WritePng(path, RenderCharts(charts, options));
}

}  // namespace anamorph::chart
