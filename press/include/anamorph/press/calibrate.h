#pragma once
// `anamorph press calibrate`: fits the Swift law (K, eps0, n) to the first
// loading of one or more run logs; the result is a material file for the next run.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anamorph/press/run_log.h"
#include "anamorph/press/swift_fit.h"

namespace anamorph::press {

// Samples on first loading (form/approach rows above every earlier height).
std::vector<BulgeSample> LoadingSamples(const RunLogData& log);

struct CalibrateSummary {
  SwiftFitSummary fit;
  Material prior;
  Sheet sheet;
  std::vector<BulgeSample> samples;
  std::vector<std::string> logs;
};

// The prior and die/sheet come from the first log's header unless `prior` is
// given; all logs must share die and sheet. Throws anamorph::Error.
CalibrateSummary CalibrateFromLogs(const std::vector<std::filesystem::path>& logs, const std::optional<Material>& prior,
                                   const SwiftFitOptions& options = {});

// Writes the fitted material to `material_file`, the fit's summary beside it
// (.summary.json) and the prior and fitted curves over the samples (.png);
// returns the summary's JSON.
std::string WriteCalibration(const std::filesystem::path& material_file, const CalibrateSummary& summary);

}  // namespace anamorph::press
