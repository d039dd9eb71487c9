// The virtual scanner's output folder: the scans as a scanner exports them,
// and the truth a test or a benchmark compares the pipeline's result with.
#include <nlohmann/json.hpp>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/json_eigen.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/simulate.h"

namespace anamorph::scan {

std::string SaveSimulatedScans(const std::filesystem::path& dir, const SimulatedScans& s,
                               const std::function<void(const std::filesystem::path&, std::size_t)>& wrote) {
  std::filesystem::create_directories(dir);
  const SimulateOptions& o = s.options;
  nlohmann::json files = nlohmann::json::array();
  for (std::size_t i = 0; i < s.scans.size(); ++i) {
    const std::string stem = "scan_" + std::to_string(i);
    SaveScan(dir / (stem + ".ply"), s.scans[i]);
    if (o.markers > 0) SaveMarkers(dir / (stem + ".markers.csv"), s.scans[i].markers);
    files.push_back({{"file", stem + ".ply"}, {"points", s.scans[i].size()}, {"scan_from_fixture", ToJson(s.scan_from_fixture[i])}});
    if (wrote) wrote(dir / (stem + ".ply"), s.scans[i].size());
  }
  const nlohmann::json truth = {{"shape", o.shape},           {"export", o.export_mode},
                                {"scans", files},             {"radius_mm", o.radius_mm},
                                {"aperture_mm", o.aperture_mm}, {"ripple_amplitude_mm", o.ripple_amplitude_mm},
                                {"noise_mm", o.noise_mm}};
  const std::string text = truth.dump(2) + "\n";
  WriteTextAtomically(dir / "truth.json", text);
  return text;
}

}  // namespace anamorph::scan
