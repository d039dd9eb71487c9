#include "report.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/json_eigen.h"

namespace anamorph::fab::internal {

using nlohmann::json;

namespace {

json CheckToJson(const SolidCheck& c) {
  return {{"closed", c.closed},
          {"manifold", c.manifold},
          {"oriented", c.oriented},
          {"self_intersecting", c.self_intersecting},
          {"self_intersections", c.self_intersections},
          {"bounds_volume", c.bounds_volume},
          {"valid_solid", c.IsSolid()},
          {"components", c.components},
          {"triangles", c.triangles},
          {"vertices", c.vertices},
          {"border_edges", c.border_edges},
          {"non_manifold_edges", c.non_manifold_edges},
          {"non_manifold_vertices", c.non_manifold_vertices},
          {"misoriented_edges", c.misoriented_edges},
          {"degenerate_faces", c.degenerate_faces},
          {"volume_mm3", c.volume_mm3},
          {"area_mm2", c.area_mm2},
          {"problems", c.Problems()}};
}


std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string Cell(const json& value) {
  if (value.is_number_float()) {
    std::ostringstream s;
    s.precision(6);
    s << value.get<double>();
    return s.str();
  }
  if (value.is_string()) return Escape(value.get<std::string>());
  return Escape(value.dump());
}

}  // namespace

json ReportToJson(const FabResult& r, const FabOptions& o, const std::string& input_name) {
  json report;
  report["input_file"] = input_name;
  report["input"] = CheckToJson(r.input_check);
  report["output"] = CheckToJson(r.output_check);
  report["volume_mm3"] = r.volume_mm3;
  report["area_mm2"] = r.area_mm2;
  report["bbox_mm"] = {{"min", ToJson(r.bbox.min())}, {"max", ToJson(r.bbox.max())}, {"size", ToJson(r.bbox.sizes())}};
  report["cast_volume_mm3"] = r.cast_volume_mm3;
  report["mass_g"] = r.mass_g;
  report["density_g_cm3"] = o.density_g_cm3;
  report["alloy"] = o.alloy;
  report["mass_by_alloy_g"] = {{kSiliconBronze.name, MassGrams(r.cast_volume_mm3, kSiliconBronze.density_g_cm3)},
                               {kTinBronze.name, MassGrams(r.cast_volume_mm3, kTinBronze.density_g_cm3)}};
  report["shrink_percent"] = o.shrink.percent;
  report["shrink_factor"] = r.shrink_factor;
  report["shrink_origin_mm"] = ToJson(r.shrink_origin);
  json wall = {{"target", r.hollowed ? o.hollow_options.wall_mm : 0.0}, {"hollow", r.hollowed}};
  if (r.wall_measured) {
    wall["min"] = r.wall.min_mm;
    wall["median"] = r.wall.median_mm;
    wall["mean"] = r.wall.mean_mm;
    wall["max"] = r.wall.max_mm;
    wall["samples"] = r.wall.samples;
    wall["thinnest_at_mm"] = ToJson(r.wall.thinnest_at);
    wall["histogram"] = {{"edges_mm", r.wall.bin_edges_mm}, {"counts", r.wall.bin_counts}};
    wall["voxel_mm"] = r.voxel_mm;
    wall["cavities"] = r.cavities;
    wall["measured_before_shrink"] = true;
  } else {
    wall["min"] = nullptr;
    wall["median"] = nullptr;
  }
  report["wall_mm"] = wall;
  json holes = json::array();
  for (const DrainHole& h : r.holes) {
    holes.push_back({{"position_mm", ToJson(h.position)},
                     {"direction", ToJson(h.direction)},
                     {"diameter_mm", h.diameter_mm},
                     {"automatic", h.automatic}});
  }
  report["holes"] = holes;
  report["base"] = {{"cut", r.base_cut}, {"height_mm", o.base.height_mm}, {"plane_z_mm", r.base_plane_z}};
  report["overhang"] = {{"angle_deg", o.overhang.angle_deg},
                        {"build_direction", ToJson(o.overhang.build_direction.normalized())},
                        {"area_mm2", r.overhang_area_mm2},
                        {"fraction", r.area_mm2 > 0.0 ? r.overhang_area_mm2 / r.area_mm2 : 0.0}};
  json steps = json::array();
  for (const RepairStep& s : r.repair.steps) steps.push_back({{"name", s.name}, {"detail", s.detail}, {"seconds", s.seconds}});
  report["repair"] = {{"performed", r.repaired},
                      {"steps", steps},
                      {"hausdorff_mm", r.repair.hausdorff_mm},
                      {"self_intersections_resolved", r.repair.self_intersections_resolved},
                      {"inside_area_removed_mm2", r.repair.inside_area_removed_mm2},
                      {"tolerance_mm", o.repair_options.tolerance_mm},
                      {"alpha_wrapped", r.repair.alpha_wrapped},
                      {"alpha_mm", r.repair.alpha_mm},
                      {"offset_mm", r.repair.offset_mm},
                      {"alpha_wrap_seconds", r.repair.alpha_wrap_seconds}};
  report["seconds"] = r.seconds;
  report["warnings"] = r.warnings;
  return report;
}

void WriteViewsPng(const std::filesystem::path& path, const mesh::TriMesh& casting, const std::vector<bool>& overhanging) {
  const int size = 420, pad = 20;
  cv::Mat image(size + 2 * pad + 24, 3 * (size + pad) + pad, CV_8UC3, cv::Scalar(255, 255, 255));
  const Eigen::RowVector3d lo = casting.V.colwise().minCoeff(), hi = casting.V.colwise().maxCoeff();
  const double scale = (size - 1) / std::max((hi - lo).maxCoeff(), 1e-9);
  // (horizontal axis, vertical axis, depth axis, depth sign towards the viewer)
  struct View {
    int u, v, w;
    double towards;
    const char* name;
  };
  const View views[3] = {{0, 2, 1, -1.0, "front (-Y)"}, {1, 2, 0, 1.0, "side (+X)"}, {0, 1, 2, 1.0, "top (+Z)"}};
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (int k = 0; k < 3; ++k) {
    const View& view = views[k];
    const int x0 = pad + k * (size + pad), y0 = pad;
    cv::rectangle(image, cv::Rect(x0, y0, size, size), cv::Scalar(235, 235, 235), cv::FILLED);
    std::vector<std::pair<double, int>> order;
    order.reserve(casting.NumFaces());
    for (int f = 0; f < casting.NumFaces(); ++f) {
      double depth = 0.0;
      for (int c = 0; c < 3; ++c) depth += casting.V(casting.F(f, c), view.w);
      order.emplace_back(depth * view.towards, f);
    }
    std::sort(order.begin(), order.end());  // far first
    for (const auto& [depth, f] : order) {
      const Eigen::Vector3d a = casting.V.row(casting.F(f, 0)), b = casting.V.row(casting.F(f, 1)),
                            c = casting.V.row(casting.F(f, 2));
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() == 0.0) continue;
      n.normalize();
      Eigen::Vector3d eye = Eigen::Vector3d::Zero();
      eye(view.w) = view.towards;
      if (n.dot(eye) <= 0.0) continue;  // back face
      const double shade = 0.25 + 0.75 * std::abs(n.dot(light));
      cv::Point corners[3];
      const Eigen::Vector3d pts[3] = {a, b, c};
      for (int i = 0; i < 3; ++i) {
        corners[i].x = x0 + static_cast<int>((pts[i](view.u) - lo(view.u)) * scale);
        corners[i].y = y0 + size - 1 - static_cast<int>((pts[i](view.v) - lo(view.v)) * scale);
      }
      const bool red = f < static_cast<int>(overhanging.size()) && overhanging[f];
      const cv::Scalar colour = red ? cv::Scalar(60 * shade, 60 * shade, 255 * shade)
                                    : cv::Scalar(120 * shade + 40, 170 * shade + 40, 200 * shade + 40);
      cv::fillConvexPoly(image, corners, 3, colour, cv::LINE_8);
    }
    cv::putText(image, view.name, cv::Point(x0, y0 + size + 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  WritePng(path, image);
}

void WriteWallHistogramPng(const std::filesystem::path& path, const WallThickness& wall, double target_mm) {
  if (wall.bin_counts.empty()) throw Error("wall histogram: no bins");
  chart::Chart c;
  char title[160];
  std::snprintf(title, sizeof title, "Wall thickness: min %.2f mm, median %.2f mm, %d samples", wall.min_mm,
                wall.median_mm, wall.samples);
  c.title = title;
  c.x = {"wall thickness", "mm", {}, {}};
  c.y = {"samples", "count", {}, {}};
  std::vector<double> counts(wall.bin_counts.begin(), wall.bin_counts.end());
  c.series.push_back({"samples per bin (the last: all thicker)", wall.bin_edges_mm, counts,
                      {60, 120, 180}, chart::Style::kBars});
  char target[64];
  std::snprintf(target, sizeof target, "target %.2f mm", target_mm);
  c.markers.push_back({target, target_mm, {220, 0, 0}});
  chart::WriteChartsPng(path, {c}, {640, 360});
}

std::string ReportHtml(const json& report, const std::vector<std::string>& images) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>anamorph fab report</title>\n"
          "<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto}table{border-collapse:collapse;"
          "margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:left}.bad{color:#b00}</style>"
          "</head><body>\n<h1>Fabrication report</h1>\n";
  html << "<p>Input: " << Cell(report["input_file"]) << "</p>\n";
  const json& warnings = report["warnings"];
  html << "<h2>Warnings (" << warnings.size() << ")</h2>\n<ul>";
  for (const json& w : warnings) html << "<li class=\"bad\">" << Cell(w) << "</li>";
  if (warnings.empty()) html << "<li>none</li>";
  html << "</ul>\n<h2>Validation before and after</h2>\n<table><tr><th>check</th><th>input</th><th>output</th></tr>";
  for (const auto& [key, value] : report["input"].items()) {
    if (key == "problems") continue;
    html << "<tr><td>" << key << "</td><td>" << Cell(value) << "</td><td>" << Cell(report["output"][key]) << "</td></tr>";
  }
  html << "</table>\n<h2>Casting</h2>\n<table>";
  auto row = [&](const std::string& name, const json& value) {
    html << "<tr><td>" << name << "</td><td>" << Cell(value) << "</td></tr>";
  };
  row("pattern volume (mm³)", report["volume_mm3"]);
  row("pattern area (mm²)", report["area_mm2"]);
  row("bounding box size (mm)", report["bbox_mm"]["size"]);
  row("metal volume after shrink (mm³)", report["cast_volume_mm3"]);
  row("alloy", report["alloy"]);
  row("density (g/cm³)", report["density_g_cm3"]);
  row("mass (g)", report["mass_g"]);
  for (const auto& [alloy, grams] : report["mass_by_alloy_g"].items()) row("mass in " + alloy + " (g)", grams);
  row("shrink allowance (%)", report["shrink_percent"]);
  row("wall target (mm)", report["wall_mm"]["target"]);
  row("wall min (mm)", report["wall_mm"]["min"]);
  row("wall median (mm)", report["wall_mm"]["median"]);
  row("drain holes", report["holes"].size());
  row("flat base", report["base"]);
  row("overhang area (mm²)", report["overhang"]["area_mm2"]);
  row("overhang", report["overhang"]);
  html << "</table>\n<h2>Repair</h2>\n<table><tr><th>step</th><th>detail</th><th>s</th></tr>";
  for (const json& step : report["repair"]["steps"]) {
    html << "<tr><td>" << Cell(step["name"]) << "</td><td>" << Cell(step["detail"]) << "</td><td>"
         << Cell(step["seconds"]) << "</td></tr>";
  }
  html << "</table>\n<p>Hausdorff distance " << (report["repair"]["self_intersections_resolved"].get<bool>()
                                                     ? "result to input (the folds inside the solid removed)"
                                                     : "input to result")
       << ": " << Cell(report["repair"]["hausdorff_mm"])
       << " mm (tolerance " << Cell(report["repair"]["tolerance_mm"]) << " mm)</p>\n<h2>Images</h2>\n";
  for (const std::string& image : images) html << "<p><img src=\"" << image << "\" alt=\"" << image << "\"></p>\n";
  html << "<h2>Timings (s)</h2>\n<table>";
  for (const auto& [key, value] : report["seconds"].items()) row(key, value);
  html << "</table>\n</body></html>\n";
  return html.str();
}

}  // namespace anamorph::fab::internal
