#pragma once
// Internal: the piece report's interactive charts (Chart.js, inlined in the
// page), described from the steps' own files: the press run log, the
// optimiser's history and the fab wall histogram.
#include <nlohmann/json.hpp>
#include <string>

#include "anamorph/piece/layout.h"

namespace anamorph::piece::internal {

// {section: [chart, ...]} for the sections with data; each chart as
// studio/web/charts.js reads it ({title, x, y, series, markers}), and
// "replaces" the PNG it stands for in the page. `report` is PieceReportJson's.
nlohmann::json ReportCharts(const PieceLayout& piece, const nlohmann::json& report);

// The <script> elements that draw `charts` into the canvases ChartCanvases made:
// Chart.js, charts.js and the chart descriptions, all inline (no network).
std::string ChartScripts(const nlohmann::json& charts);

// The canvases of one section's charts.
std::string ChartCanvases(const nlohmann::json& charts, const std::string& section);

}  // namespace anamorph::piece::internal
