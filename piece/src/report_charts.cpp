#include "report_charts.h"

#include <cmath>
#include <fstream>
#include <string_view>

#include "anamorph/mesh/error.h"
#include "anamorph/press/run_log.h"

namespace anamorph {
// Generated at build time (cmake/web_packages.cmake): Chart.js's UMD build and studio/web/charts.js.
std::string_view ChartJsSource();
std::string_view ChartsScriptSource();
}  // namespace anamorph

namespace anamorph::piece::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The colours of the PNG charts (press/src/run_plot.cpp, optics, fab).
constexpr const char* kRunBlue = "#285ac8";
constexpr const char* kHeightGreen = "#1e8c3c";
constexpr const char* kGrey = "#969696";
constexpr const char* kPhaseColours[] = {"#1e78c8", "#d22828", "#28a028", "#a028a0"};
constexpr size_t kMaxPoints = 1500;  // per series: enough for the page's width

json Axis(const std::string& title, const std::string& unit) { return {{"title", title}, {"unit", unit}}; }

json Series(const std::string& label, const std::vector<double>& x, const std::vector<double>& y, const char* colour,
            const std::string& style) {
  return {{"label", label}, {"x", x}, {"y", y}, {"colour", colour}, {"style", style}};
}

json PressCharts(const PieceLayout& piece, const json& summary) {
  const fs::path log = piece.press() / "run.csv";
  if (!fs::exists(log)) return json::array();
  press::RunLogData data;
  try {
    data = press::ReadRunLog(log);
  } catch (const Error&) {
    return json::array();  // the PNG stays in its place
  }
  if (data.rows.size() < 2) return json::array();
  const size_t step = (data.rows.size() + kMaxPoints - 1) / kMaxPoints;
  std::vector<double> t, p, h;
  for (size_t i = 0; i < data.rows.size(); i += step) {
    t.push_back(data.rows[i].t_s);
    p.push_back(data.rows[i].pressure_bar);
    h.push_back(data.rows[i].height_mm);
  }
  json height = {{"title", "Dome height during the run"},
                 {"x", Axis("time", "s")},
                 {"y", Axis("dome height", "mm")},
                 {"series", {Series("run", t, h, kHeightGreen, "line")}}};
  if (summary.is_object() && summary.value("target_height_mm", json()).is_number()) {
    const double target = summary["target_height_mm"];
    char label[64];
    std::snprintf(label, sizeof label, "target %.1f mm", target);
    height["series"].push_back(Series(label, {t.front(), t.back()}, {target, target}, kGrey, "line"));
  }
  return {{{"title", "Pressure during the run"},
           {"x", Axis("time", "s")},
           {"y", Axis("pressure", "bar")},
           {"series", {Series("run", t, p, kRunBlue, "line")}}},
          height};
}

json OptimizeCharts(const PieceLayout& piece) {
  std::ifstream in(piece.optimize() / "optimize.json");
  if (!in) return json::array();
  const json report = json::parse(in, nullptr, false);
  if (!report.is_object() || !report.contains("history") || !report["history"].is_array()) return json::array();
  json series = json::array();
  std::vector<std::string> phases;
  std::vector<std::vector<double>> xs, ys;
  for (const json& entry : report["history"]) {
    if (!entry.value("E_best", json()).is_number()) continue;  // no feasible placement yet
    const std::string phase = entry.value("phase", "search");
    size_t k = 0;
    while (k < phases.size() && phases[k] != phase) ++k;
    if (k == phases.size()) {
      phases.push_back(phase);
      xs.emplace_back();
      ys.emplace_back();
    }
    xs[k].push_back(entry.value("iteration", 0.0));
    ys[k].push_back(entry["E_best"].get<double>());
  }
  if (phases.empty()) return json::array();
  for (size_t k = 0; k < phases.size(); ++k) series.push_back(Series(phases[k], xs[k], ys[k], kPhaseColours[k % 4], "linepoints"));
  json y = Axis("artifact energy E", "px");
  y["min"] = 0;  // from 0, so a halving looks like one
  return {{{"title", "Placement optimisation: E, best so far"}, {"x", Axis("search iteration", "count")}, {"y", y},
           {"series", series}}};
}

json FabCharts(const json& fab) {
  if (!fab.is_object()) return json::array();
  const json wall = fab.value("wall_mm", json::object());
  if (!wall.contains("histogram")) return json::array();
  const json& histogram = wall["histogram"];
  const std::vector<double> edges = histogram.value("edges_mm", std::vector<double>{});
  const std::vector<double> counts = histogram.value("counts", std::vector<double>{});
  if (counts.empty() || edges.size() != counts.size() + 1) return json::array();
  json chart = {{"title", "Wall thickness"},
                {"x", Axis("wall thickness", "mm")},
                {"y", Axis("samples", "count")},
                {"series", {Series("samples per bin (the last: all thicker)", edges, counts, "#3c78b4", "bars")}},
                {"markers", json::array()}};
  if (wall.value("target", json()).is_number()) {
    char label[64];
    std::snprintf(label, sizeof label, "target %.2f mm", wall["target"].get<double>());
    chart["markers"].push_back({{"label", label}, {"x", wall["target"]}, {"colour", "#dc0000"}});
  }
  return {chart};
}

// Written inside <script>: "</" would end the element early.
std::string ScriptSafe(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') out += "\\";
  }
  return out;
}

}  // namespace

json ReportCharts(const PieceLayout& piece, const json& report) {
  json charts = json::object();
  auto add = [&](const std::string& section, const std::string& png, json list) {
    if (!list.empty()) charts[section] = {{"replaces", png}, {"charts", std::move(list)}};
  };
  add("press", "press/run.png", PressCharts(piece, report.value("press", json())));
  add("optimize", "optimize/optimize_plot.png", OptimizeCharts(piece));
  add("fab", "fab/wall_histogram.png", FabCharts(report.value("fab", json())));
  return charts;
}

std::string ChartCanvases(const json& charts, const std::string& section) {
  if (!charts.contains(section)) return "";
  std::string html;
  for (size_t i = 0; i < charts[section]["charts"].size(); ++i)
    html += "<div class=\"chart\"><canvas id=\"chart-" + section + "-" + std::to_string(i) + "\"></canvas></div>";
  return html;
}

std::string ChartScripts(const json& charts) {
  if (charts.empty()) return "";
  std::string html = "<script>\n" + std::string(ChartJsSource()) + "\n</script>\n<script>\n" +
                     std::string(ChartsScriptSource()) + "\n</script>\n<script type=\"application/json\" id=\"chart-specs\">" +
                     ScriptSafe(charts.dump()) + "</script>\n";
  html += R"(<script>
(function () {
  var specs = JSON.parse(document.getElementById('chart-specs').textContent), drawn = 0;
  Object.keys(specs).forEach(function (section) {
    specs[section].charts.forEach(function (spec, i) {
      window.anamorphChart(document.getElementById('chart-' + section + '-' + i), spec, 'light');
      ++drawn;
    });
  });
  document.body.setAttribute('data-charts', String(drawn));
})();
</script>
)";
  return html;
}

}  // namespace anamorph::piece::internal
