#include "anamorph/press/run_plot.h"

#include <algorithm>
#include <cstdio>

#include "anamorph/chart/chart.h"

namespace anamorph::press {

namespace {

constexpr chart::Rgb kRun{40, 90, 200}, kPrior{150, 150, 150}, kFitted{210, 50, 40}, kHeight{30, 140, 60};

chart::Series ModelCurve(const std::string& label, const BulgeModel& m, double h_max, chart::Rgb colour) {
  chart::Series s{label, {}, {}, colour, chart::Style::kLine};
  for (int i = 0; i <= 120; ++i) {
    const double h = h_max * i / 120.0;
    s.x.push_back(h);
    s.y.push_back(10.0 * m.LoadingPressureMpa(h));  // MPa -> bar
  }
  return s;
}

const chart::Axis kTime{"time", "s", {}, {}}, kPressure{"pressure", "bar", {}, {}}, kHeightAxis{"dome height", "mm", {}, {}};

}  // namespace

void WriteRunPlot(const std::filesystem::path& path, const std::vector<LogRow>& rows, const BulgeModel& prior,
                  const BulgeModel* fitted, double target) {
  chart::Series p{"run", {}, {}, kRun, chart::Style::kLine}, h{"run", {}, {}, kHeight, chart::Style::kLine},
      ph{"run", {}, {}, kRun, chart::Style::kLine};
  double h_max = target;
  for (const auto& r : rows) {
    p.x.push_back(r.t_s); p.y.push_back(r.pressure_bar);
    h.x.push_back(r.t_s); h.y.push_back(r.height_mm);
    ph.x.push_back(r.height_mm); ph.y.push_back(r.pressure_bar);
    h_max = std::max(h_max, r.height_mm);
  }
  if (rows.empty()) {  // a run that logged nothing still gets its picture: the model alone
    p = {"no samples", {0.0}, {0.0}, kRun, chart::Style::kPoints};
    h = {"no samples", {0.0}, {0.0}, kHeight, chart::Style::kPoints};
  }
  chart::Chart pressure{"Pressure during the run", kTime, kPressure, {p}, {}};
  chart::Chart height{"Dome height during the run", kTime, kHeightAxis, {h}, {}};
  if (!rows.empty() && target > 0) {
    char label[64];
    std::snprintf(label, sizeof label, "target %.1f mm", target);
    height.series.push_back({label, {rows.front().t_s, rows.back().t_s}, {target, target}, kPrior, chart::Style::kLine});
  }
  chart::Chart model{"Pressure against height", kHeightAxis, kPressure, {ModelCurve("prior model", prior, h_max, kPrior)},
                     {}};
  if (fitted) model.series.push_back(ModelCurve("refit", *fitted, h_max, kFitted));
  if (!rows.empty()) model.series.push_back(ph);
  chart::WriteChartsPng(path, {pressure, height, model}, {900, 300});
}

void WriteBulgePlot(const std::filesystem::path& path, const std::vector<double>& hs, const std::vector<double>& ps,
                    const std::vector<const BulgeModel*>& models) {
  double h_max = 1.0;
  for (double v : hs) h_max = std::max(h_max, v);
  const chart::Rgb colours[] = {kPrior, kFitted, kHeight};
  chart::Chart c{"Bulge calibration: pressure against height", kHeightAxis, kPressure, {}, {}};
  // The logs first, so the model curves are drawn over their dense points.
  if (!hs.empty()) c.series.push_back({"logs", hs, ps, kRun, chart::Style::kPoints});
  for (size_t i = 0; i < models.size(); ++i)
    c.series.push_back(ModelCurve(i == 0 ? "prior model" : i == 1 ? "fitted" : "model " + std::to_string(i + 1), *models[i], h_max, colours[i % 3]));
  chart::WriteChartsPng(path, {c}, {900, 450});
}

}  // namespace anamorph::press
