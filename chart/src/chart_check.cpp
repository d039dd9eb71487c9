#include <cmath>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/error.h"

namespace anamorph::chart {

std::string Axis::Label() const { return unit.empty() ? title : title + " (" + unit + ")"; }

void Chart::Check() const {
  const std::string where = "chart \"" + title + "\"";
  if (title.empty()) throw Error("chart: title is empty: every chart says what it shows");
  if (x.title.empty() || y.title.empty()) throw Error(where + ": an axis has no title: name both axes");
  if (series.empty()) throw Error(where + ": no series: give at least one");
  for (const Series& s : series) {
    const std::string of = where + " series \"" + s.label + "\"";
    if (s.label.empty()) throw Error(where + ": a series has no label: the legend names every series");
    if (s.style == Style::kBars) {
      if (s.y.empty() || s.x.size() != s.y.size() + 1)
        throw Error(of + ": " + std::to_string(s.x.size()) + " bin edges for " + std::to_string(s.y.size()) +
                    " bars: bars need one edge more than heights, and at least one bar");
    } else if (s.x.size() != s.y.size() || s.x.empty()) {
      throw Error(of + ": " + std::to_string(s.x.size()) + " x values and " + std::to_string(s.y.size()) +
                  " y values: give the same number, at least one");
    }
    for (const std::vector<double>* values : {&s.x, &s.y})
      for (double v : *values)
        if (!std::isfinite(v)) throw Error(of + ": value " + Str(v) + ": every value must be finite");
  }
  for (const Marker& m : markers) {
    if (m.label.empty() || !std::isfinite(m.x))
      throw Error(where + ": marker \"" + m.label + "\" at x = " + Str(m.x) + ": a marker needs a label and a finite x");
  }
  for (const Axis* axis : {&x, &y}) {
    if ((axis->min && !std::isfinite(*axis->min)) || (axis->max && !std::isfinite(*axis->max)) ||
        (axis->min && axis->max && *axis->min >= *axis->max))
      throw Error(where + " axis \"" + axis->title + "\": fixed limits must be finite with min < max");
  }
}

void RenderOptions::Check() const {
  if (width < 200) throw Error("chart width = " + std::to_string(width) + ": must be >= 200 pixels");
  if (panel_height < 120) throw Error("chart panel_height = " + std::to_string(panel_height) + ": must be >= 120 pixels");
}

}  // namespace anamorph::chart
