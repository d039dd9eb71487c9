#include "anamorph/press/calibrate.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/run_plot.h"

namespace anamorph::press {

std::vector<BulgeSample> LoadingSamples(const RunLogData& log) {
  std::vector<BulgeSample> out;
  double h_max = -1e30;
  for (const auto& r : log.rows) {
    const bool forming = r.state == "form" || r.state == "approach";
    if (forming && r.height_mm > h_max + 0.05 && r.pressure_bar > 0.0) out.push_back({r.height_mm, r.pressure_bar});
    if (forming || r.state == "hold") h_max = std::max(h_max, r.height_mm);
  }
  return out;
}

namespace {
double HeaderNumber(const RunLogData& d, const std::string& key, const std::string& where) {
  auto it = d.header.find(key);
  if (it == d.header.end()) throw Error(where + ": the header has no \"" + key + "\" line (not a press run log?)");
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw Error(where + ": header \"" + key + "\" is not a number");
  }
}
}  // namespace

CalibrateSummary CalibrateFromLogs(const std::vector<std::filesystem::path>& logs, const std::optional<Material>& prior,
                                   const SwiftFitOptions& options) {
  if (logs.empty()) throw Error("press calibrate: give at least one run log (run.csv)");
  CalibrateSummary s;
  for (size_t i = 0; i < logs.size(); ++i) {
    const RunLogData d = ReadRunLog(logs[i]);
    const std::string where = "run log " + logs[i].string();
    Sheet sheet{HeaderNumber(d, "die_diameter_mm", where) / 2.0, HeaderNumber(d, "sheet_thickness_mm", where)};
    if (i == 0) {
      s.sheet = sheet;
      if (prior) {
        s.prior = *prior;
      } else {
        auto it = d.header.find("material");
        if (it == d.header.end()) throw Error(where + ": no material in the header; pass --material");
        s.prior = ParseMaterial(it->second, where + " (material header)");
      }
    } else if (std::abs(sheet.die_radius_mm - s.sheet.die_radius_mm) > 1e-6 || std::abs(sheet.thickness_mm - s.sheet.thickness_mm) > 1e-6) {
      throw Error(where + ": die or sheet differs from the first log; calibrate one die and sheet at a time");
    }
    const auto samples = LoadingSamples(d);
    s.samples.insert(s.samples.end(), samples.begin(), samples.end());
    s.logs.push_back(logs[i].string());
  }
  s.fit = FitSwift(s.samples, s.prior, s.sheet, options);
  return s;
}

std::string WriteCalibration(const std::filesystem::path& material_file, const CalibrateSummary& s) {
  if (material_file.has_parent_path()) std::filesystem::create_directories(material_file.parent_path());
  SaveMaterial(material_file, s.fit.material);
  const nlohmann::json j = {{"material_file", material_file.string()},
                            {"k_mpa", s.fit.material.k_mpa},
                            {"eps0", s.fit.material.eps0},
                            {"n", s.fit.material.n},
                            {"prior", {{"k_mpa", s.prior.k_mpa}, {"eps0", s.prior.eps0}, {"n", s.prior.n}}},
                            {"samples", s.fit.samples},
                            {"rms_before_bar", s.fit.rms_before_bar},
                            {"rms_after_bar", s.fit.rms_after_bar},
                            {"converged", s.fit.converged},
                            {"logs", s.logs},
                            {"ceres", s.fit.report}};
  std::filesystem::path summary = material_file;
  summary.replace_extension(".summary.json");
  const std::string text = j.dump(2) + "\n";
  WriteTextAtomically(summary, text);
  std::vector<double> heights, pressures;
  for (const auto& x : s.samples) heights.push_back(x.height_mm), pressures.push_back(x.pressure_bar);
  const BulgeModel prior_model(s.prior, s.sheet), fitted(s.fit.material, s.sheet);
  std::filesystem::path png = material_file;
  png.replace_extension(".png");
  WriteBulgePlot(png, heights, pressures, {&prior_model, &fitted});
  return text;
}

}  // namespace anamorph::press
