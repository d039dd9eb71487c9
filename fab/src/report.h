#pragma once
// Internal: the fabrication report (JSON, HTML page, PNG images).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "anamorph/fab/fab.h"

namespace anamorph::fab::internal {

nlohmann::json ReportToJson(const FabResult& result, const FabOptions& options, const std::string& input_name);

// Three orthographic views (front, side, top), shaded, overhangs in red.
void WriteViewsPng(const std::filesystem::path& path, const mesh::TriMesh& casting, const std::vector<bool>& overhanging);

// Bar chart of the wall-thickness histogram with the target marked.
void WriteWallHistogramPng(const std::filesystem::path& path, const WallThickness& wall, double target_mm);

// Readable page: every figure of `report`, the images by their file names.
std::string ReportHtml(const nlohmann::json& report, const std::vector<std::string>& images);

}  // namespace anamorph::fab::internal
