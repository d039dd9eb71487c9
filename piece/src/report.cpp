#include "anamorph/piece/report.h"

#include <fstream>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/piece/status.h"
#include "anamorph/piece/step_record.h"
#include "base64.h"
#include "report_charts.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json ReadJsonOr(const fs::path& file, json fallback) {
  std::ifstream in(file);
  if (!in) return fallback;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return fallback;
  }
}

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Number(const json& value, int decimals = 2) {
  if (!value.is_number()) return value.is_null() ? "&ndash;" : Escape(value.dump());
  return Fixed(value.get<double>(), decimals);
}

// The images of each section, relative to the piece folder.
const std::vector<std::pair<std::string, std::vector<std::string>>>& SectionImages() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> images = {
      {"press", {"press/run.png"}},
      {"scan", {"scan/deviation.png", "scan/reference_deviation.png"}},
      {"deflect", {"deflect/slope_urad.png", "deflect/height_um.png",
                   // the demo's: both sculptures seen in the mirror as polished (green 0 px, red >= 3 px)
                   "demo/error_in_polished_mirror_scan.png", "demo/error_in_polished_mirror_measured.png"}},
      {"views", {"sculpt/view_intended.png", "sculpt/view_artifacts.png"}},
      {"installation", {"sculpt/side_view.png"}},
      {"zone", {"sculpt/viewing_zone.png"}},
      {"optimize", {"optimize/optimize_plot.png", "optimize/view_artifacts.png", "optimize/side_view.png"}},
      {"fab", {"fab/views.png", "fab/wall_histogram.png"}}};
  return images;
}

std::string Image(const PieceLayout& piece, const std::string& relative) {
  const std::string bytes = ReadFileBytes(piece.root() / relative, "the report's image " + relative);
  return "<figure><img alt=\"" + Escape(relative) + "\" src=\"data:image/png;base64," + Base64(bytes) +
         "\"><figcaption>" + Escape(relative) + "</figcaption></figure>";
}

std::string Rows(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string html = "<table>";
  for (const auto& [key, value] : rows) html += "<tr><th>" + Escape(key) + "</th><td>" + value + "</td></tr>";
  return html + "</table>";
}

// Where a visitor sees it right: the sweet spot to mark on the floor.
std::string ZoneRows(const json& z) {
  if (!z.is_object() || !z.value("enabled", false)) {
    return "<p class=\"missing\">The viewing zone is off (installation viewing_zone.enabled).</p>";
  }
  const json& s = z["sweet_spot"];
  const json& centre = s.is_object() ? s["centre_floor_mm"] : json(nullptr);
  const json& region = z["region"];
  return Rows({{"sweet spot on the floor (mm, width × depth)",  // keys are escaped: characters, not entities
                s.is_object() ? Number(s["width_mm"], 0) + " &times; " + Number(s["depth_mm"], 0)
                              : "none: the design eye itself reads wrong"},
               {"its centre on the floor (x, y, z mm)",
                centre.is_array() ? Number(centre[0], 0) + ", " + Number(centre[1], 0) + ", " + Number(centre[2], 0) + " (" +
                                        Escape(s.value("floor", "")) + ")"
                                  : "&ndash;"},
               {"eye positions right (median ≤ 1 px)", Number(region["points"], 0) + " of " + Number(region["of"], 0)},
               {"grid (± mm: horizontal, vertical, depth)",
                z["half_extent_mm"].is_array() ? Number(z["half_extent_mm"][0], 0) + ", " + Number(z["half_extent_mm"][1], 0) +
                                                     ", " + Number(z["half_extent_mm"][2], 0)
                                               : "&ndash;"},
               {"zone render (px)", Number(z["width"], 0) + " &times; " + Number(z["height"], 0)}});
}

// The mirror as polished: what deflectometry measured against the scan, and
// whether the last sculpt traced it.
std::string DeflectRows(const json& d, const json& sculpt) {
  std::string traced = "not sculpted yet";
  if (sculpt.is_object()) {
    traced = "the scan (run sculpt again)";
    for (const json& o : sculpt["optics"]) {
      if (o.value("measured", false)) traced = "this measurement";
    }
  }
  const json coverage = d["coverage"].is_number() ? json(100 * d["coverage"].get<double>()) : json(nullptr);
  return Rows({{"coverage of the mirror (%)", Number(coverage, 1)},
               {"slope RMS against the scan (µrad)", Number(d["slope_rms_urad"], 1)},
               {"height correction RMS / PV (µm)", Number(d["height_rms_um"], 2) + " / " + Number(d["height_pv_um"], 2)},
               {"fringe confidence median / 10th percentile", Number(d["confidence"]["median"], 3) + " / " +
                                                                  Number(d["confidence"]["p10"], 3)},
               {"rig", Escape(d.value("rig_source", "?"))},
               {"the last sculpt traced", Escape(traced)}});
}

std::string SectionBody(const std::string& id, const json& r) {
  const json& d = r[id];
  if (d.is_null()) return "<p class=\"missing\">This step has not run yet.</p>";
  if (id == "press") {
    return Rows({{"state", Escape(d.value("state", "?"))},
                 {"target height (mm)", Number(d["target_height_mm"])},
                 {"final height after springback (mm)", Number(d["final_height_mm"])},
                 {"peak pressure (bar)", Number(d["peak_pressure_bar"])},
                 {"faults", std::to_string(d["faults"].size())}});
  }
  if (id == "scan") {
    std::vector<std::pair<std::string, std::string>> rows = {
        {"points in / used", Number(d["points_in"], 0) + " / " + Number(d["points_used"], 0)},
        {"fit model", Escape(d["fit"].value("model", "?"))},
        {"fit RMS (mm)", Number(d["fit"]["rms_mm"], 4)},
        {"best-fit sphere radius (mm)", Number(d["fit"]["sphere_radius_mm"], 1)},
        {"aperture (mm)", Number(d["aperture_diameter_mm"], 1)},
        {"slope error (mrad)", Number(d["fit"]["slope_error_mrad"], 3)}};
    // Scanned from photos: the size of everything rests on the marker scale.
    if (d.contains("photos")) {
      const json& sc = d["photos"]["scale"];
      const json relative = sc["relative_error"].is_number() ? json(100 * sc["relative_error"].get<double>()) : json(nullptr);
      rows.push_back({"scale (mm per model unit)", Number(sc["mm_per_unit"], 6) + " &plusmn; " + Number(sc["mm_per_unit_error"], 6) +
                                                       " (" + Number(relative, 3) + " %, " + Escape(sc.value("source", "?")) + ")"});
      rows.push_back({"markers used", Number(sc["markers_used"], 0) + " (sides spread " +
                                          Number(sc["marker_side_spread"].is_number() ? json(100 * sc["marker_side_spread"].get<double>()) : json(nullptr), 3) +
                                          " %)"});
    }
    return Rows(rows);
  }
  if (id == "deflect") return DeflectRows(d, r["views"]);
  if (id == "views" || id == "installation") {
    const json& size = d["sculpture"]["bbox_mm"]["size"];
    return Rows({{"verification agreement", Number(d["verification"]["agreement"], 4)},
                 {"error p95 (px)", Number(d["verification"]["error_px_p95"], 3)},
                 {"artifacts R / O / P", Number(d["artifacts"]["R"], 0) + " / " + Number(d["artifacts"]["O"], 0) + " / " +
                                             Number(d["artifacts"]["P"], 0)},
                 {"E (px)", Number(d["artifacts"]["E"], 1)},
                 {"deformed sculpture size (mm)",
                  size.is_array() ? Number(size[0], 0) + " &times; " + Number(size[1], 0) + " &times; " + Number(size[2], 0)
                                  : "&ndash;"}});
  }
  if (id == "zone") return ZoneRows(d["viewing_zone"]);
  if (id == "optimize") {
    std::string changed;
    for (const json& c : d["changed"]) changed += Escape(c.value("name", "")) + ": " + Number(c["from"], 3) + " &rarr; " + Number(c["to"], 3) + "<br>";
    return Rows({{"E before", Number(d["E_before"], 1)},
                 {"E after", Number(d["E_after"], 1)},
                 {"evaluations", Number(d["evaluations"], 0)},
                 {"changed", changed.empty() ? "nothing" : changed}});
  }
  if (id == "fab") {
    const json& out = d["output"];
    const json& bbox = d["bbox_mm"];
    return Rows({{"closed / manifold / self-intersecting",
                  Escape(out["closed"].dump() + " / " + out["manifold"].dump() + " / " + out["self_intersecting"].dump())},
                 {"bounds a volume", Escape(out["bounds_volume"].dump())},
                 {"triangles", Number(out["triangles"], 0)},
                 {"volume (mm³)", Number(d["volume_mm3"], 0)},  // keys are escaped: the character, not an entity
                 {"mass (g)", Number(d["mass_g"], 0) + " (" + Number(d["density_g_cm3"], 1) + " g/cm&sup3;)"},
                 {"shrink allowance (%)", Number(d["shrink_percent"], 1)},
                 {"wall min / median (mm)", Number(d["wall_mm"]["min"]) + " / " + Number(d["wall_mm"]["median"])},
                 {"bounding box (mm)", Escape(bbox.dump())}});
  }
  return "";
}

}  // namespace

json PieceReportJson(const PieceLayout& piece) {
  json r;
  r["piece"] = fs::absolute(piece.root()).lexically_normal().string();
  r["version"] = Version();
  r["press"] = ReadJsonOr(piece.press() / "summary.json", nullptr);
  r["scan"] = ReadJsonOr(piece.scan() / "summary.json", nullptr);
  r["deflect"] = ReadJsonOr(piece.deflect() / "summary.json", nullptr);
  r["views"] = ReadJsonOr(piece.sculpt() / "summary.json", nullptr);
  r["installation"] = r["views"];
  r["zone"] = r["views"];
  r["optimize"] = ReadJsonOr(piece.optimize() / "optimize.json", nullptr);
  if (!r["optimize"].is_null()) r["optimize"].erase("history");  // in optimize/optimize.json
  r["fab"] = ReadJsonOr(piece.fab() / "report.json", nullptr);
  json steps = json::array(), warnings = json::array();
  for (const StepStatus& s : PieceStatus(piece)) {
    if (s.step == "report") continue;
    json step = {{"step", s.step}, {"state", ToString(s.state)}, {"reasons", s.reasons}};
    if (s.record) {
      step["finished_utc"] = s.record->finished_utc;
      step["version"] = s.record->version;
      for (const std::string& w : s.record->warnings) warnings.push_back({{"step", s.step}, {"warning", w}});
    }
    steps.push_back(step);
  }
  r["steps"] = steps;
  r["warnings"] = warnings;
  json images = json::object();
  for (const auto& [section, files] : SectionImages()) {
    images[section] = json::array();
    for (const std::string& f : files) {
      if (fs::exists(piece.root() / f)) images[section].push_back(f);
    }
  }
  r["images"] = images;
  return r;
}

std::string PieceReportHtml(const PieceLayout& piece, const json& r) {
  static const std::vector<std::pair<std::string, std::string>> sections = {
      {"press", "Press run"}, {"scan", "Mirror scan"},
      {"deflect", "Mirror as polished (deflectometry)"}, {"views", "Intended and physical views"},
      {"installation", "Installation (side view)"}, {"zone", "Viewing zone (where a visitor sees it right)"},
      {"optimize", "Placement optimisation"}, {"fab", "Casting"}};
  std::string html = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Piece report</title>
<style>
body{font-family:sans-serif;margin:2em;max-width:70em;color:#222}
section{border-top:1px solid #ccc;padding:0.5em 0}
table{border-collapse:collapse}th{text-align:left;padding-right:1.5em;font-weight:normal;color:#555}
figure{display:inline-block;margin:0.5em}img{max-width:32em;border:1px solid #ddd}
.chart{position:relative;height:320px;max-width:60em;margin:0.5em 0}
.warning{color:#a00}.stale{color:#a60}.missing{color:#888}
</style></head><body>
)";
  html += "<h1>Piece report</h1><p>" + Escape(r["piece"].get<std::string>()) + " &mdash; anamorph " +
          Escape(r["version"].get<std::string>()) + "</p>\n";
  html += "<section id=\"status\"><h2>Steps</h2><table>";
  for (const json& s : r["steps"]) {
    const std::string state = s["state"];
    std::string reasons;
    for (const json& why : s["reasons"]) reasons += Escape(why.get<std::string>()) + "<br>";
    html += "<tr><th>" + Escape(s["step"].get<std::string>()) + "</th><td class=\"" + (state == "stale" ? "stale" : "") +
            "\">" + Escape(state) + "</td><td>" + reasons + "</td></tr>";
  }
  html += "</table></section>\n";
  // A chart PNG whose data the page has is drawn interactively in its place.
  const json charts = internal::ReportCharts(piece, r);
  for (const auto& [id, title] : sections) {
    html += "<section id=\"" + id + "\"><h2>" + title + "</h2>" + SectionBody(id, r) + internal::ChartCanvases(charts, id);
    for (const json& f : r["images"][id]) {
      if (!charts.contains(id) || charts[id]["replaces"] != f) html += Image(piece, f.get<std::string>());
    }
    html += "</section>\n";
  }
  html += "<section id=\"warnings\"><h2>Warnings</h2>";
  if (r["warnings"].empty()) html += "<p>None.</p>";
  html += "<ul>";
  for (const json& w : r["warnings"]) {
    html += "<li class=\"warning\">" + Escape(w["step"].get<std::string>()) + ": " + Escape(w["warning"].get<std::string>()) + "</li>";
  }
  html += "</ul></section>\n";
  html += internal::ChartScripts(charts);
  // Lets a reader (or a headless browser) confirm every picture decoded.
  html += R"(<script>
window.addEventListener('load', function () {
  var images = document.images, ok = 0;
  for (var i = 0; i < images.length; ++i) if (images[i].complete && images[i].naturalWidth > 0) ++ok;
  document.body.setAttribute('data-images', ok + '/' + images.length);
});
</script>
</body></html>
)";
  return html;
}

fs::path WritePieceReport(const PieceLayout& piece) {
  std::vector<fs::path> inputs;
  for (const std::string& step : StepNames()) {
    if (step != "report" && fs::exists(StepDir(piece, step) / "step.json")) inputs.push_back(StepDir(piece, step) / "step.json");
  }
  StepRecord record = MakeStepRecord(piece, "report", inputs);
  const json report = PieceReportJson(piece);
  fs::create_directories(piece.report());
  WriteTextAtomically(piece.report() / "report.json", report.dump(2) + "\n");
  WriteTextAtomically(piece.report() / "report.html", PieceReportHtml(piece, report));
  record.results = {{"html", "report/report.html"}, {"warnings", report["warnings"].size()}};
  WriteStepRecord(piece.report(), record);
  return piece.report() / "report.html";
}

}  // namespace anamorph::piece
