#pragma once
// PNG charts of a run (chart/): pressure and height against time, and
// pressure against height with the bulge-model loading curves.
#include <filesystem>
#include <vector>

#include "anamorph/press/bulge_model.h"
#include "anamorph/press/run_log.h"

namespace anamorph::press {

// `fitted` may be null. Written atomically.
void WriteRunPlot(const std::filesystem::path& path, const std::vector<LogRow>& rows, const BulgeModel& prior,
                  const BulgeModel* fitted, double target_height_mm);

// Pressure against height: measured points with model curves (calibration plot).
void WriteBulgePlot(const std::filesystem::path& path, const std::vector<double>& heights_mm,
                    const std::vector<double>& pressures_bar, const std::vector<const BulgeModel*>& models);

}  // namespace anamorph::press
