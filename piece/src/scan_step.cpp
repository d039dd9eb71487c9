#include <algorithm>

#include "anamorph/mesh/error.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/steps.h"
#include "stale_warnings.h"

namespace anamorph::piece {

namespace {

const char* const kMarkerSuffix = ".markers.csv";

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The marker file a scanner exported beside a scan: scan_0.ply -> scan_0.markers.csv.
std::filesystem::path MarkerFileOf(const std::filesystem::path& scan) {
  std::filesystem::path m = scan;
  m.replace_extension(kMarkerSuffix);
  return m;
}

}  // namespace

std::vector<std::filesystem::path> ScanFiles(const PieceLayout& piece) {
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(piece.scans())) {
    for (const auto& entry : std::filesystem::directory_iterator(piece.scans())) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && name[0] != '.' && name != "README.txt" && !EndsWith(name, kMarkerSuffix)) {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

scan::ScanResult RunScanStep(const PieceLayout& piece, scan::ScanOptions options, const StepProgress& progress) {
  const std::vector<std::filesystem::path> inputs = ScanFiles(piece);
  if (inputs.empty()) {
    throw Error(piece.scans().string() + " holds no scans; put the scanner's files (PLY, PCD, OBJ, STL, XYZ) there, "
                "or make some with `anamorph scan simulate`");
  }
  if (progress) {
    for (const std::string& w : internal::StaleUpstreamWarnings(piece, "scan")) progress("warning: " + w);
  }
  options.mesh.canonical = true;  // the installation places the mirror in its own frame
  const std::filesystem::path dome = piece.press() / "dome.ply";
  std::vector<std::filesystem::path> recorded = inputs;
  if (options.reference.empty() && std::filesystem::exists(dome)) {
    options.reference = dome.string();
    recorded.push_back(dome);
  }
  // Reference markers exported by the scanner, when every scan has its file.
  if (options.marker_files.empty() &&
      std::all_of(inputs.begin(), inputs.end(), [](const auto& f) { return std::filesystem::exists(MarkerFileOf(f)); })) {
    for (const auto& f : inputs) {
      options.marker_files.push_back(MarkerFileOf(f));
      recorded.push_back(MarkerFileOf(f));
    }
  }
  if (progress && !options.progress) options.progress = progress;
  StepRecord record = MakeStepRecord(piece, "scan", recorded);
  const scan::ScanResult result = scan::RunScan(inputs, piece.scan(), options);
  record.options = {{"reference", options.reference}, {"canonical", true}, {"markers", !options.marker_files.empty()}};
  record.results = {{"points_in", result.points_in},
                    {"points_used", result.points_used},
                    {"fit_rms_mm", result.fit.rms_mm},
                    {"sphere_radius_mm", result.fit.sphere_radius_mm},
                    {"reference_rms_mm", result.has_reference ? nlohmann::json(result.reference_rms_mm) : nlohmann::json(nullptr)}};
  record.warnings = result.warnings;
  WriteStepRecord(piece.scan(), record);
  return result;
}

}  // namespace anamorph::piece
