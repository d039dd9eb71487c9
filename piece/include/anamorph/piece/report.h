#pragma once
// The piece report: one self-contained HTML page (images embedded, no
// network needed) and the JSON it is built from, for the sculptor and the
// foundry: press run, scan deviation, intended and physical views with
// artifacts, installation side view with dimensions, optimisation,
// fabrication checks, volume, mass and size, every warning of every step.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "anamorph/piece/layout.h"

namespace anamorph::piece {

// What the report shows, gathered from the steps' outputs (steps not run are
// marked so).
nlohmann::json PieceReportJson(const PieceLayout& piece);

// The page for a report document; images are read from the piece folder.
std::string PieceReportHtml(const PieceLayout& piece, const nlohmann::json& report);

// Writes PIECE/report/report.json and PIECE/report/report.html (atomically)
// and the report step's record; returns the HTML file.
std::filesystem::path WritePieceReport(const PieceLayout& piece);

}  // namespace anamorph::piece
