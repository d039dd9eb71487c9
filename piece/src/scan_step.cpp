#include <algorithm>

#include "anamorph/mesh/error.h"
#include "anamorph/press/press_config.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/scan_step.h"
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

// The mirror in its own frame, compared with the press's dome when it exists.
void PieceScanOptions(const PieceLayout& piece, scan::ScanOptions* options, std::vector<std::filesystem::path>* recorded) {
  options->mesh.canonical = true;  // the installation places the mirror in its own frame
  const std::filesystem::path dome = piece.press() / "dome.ply";
  if (options->reference.empty() && std::filesystem::exists(dome)) {
    options->reference = dome.string();
    recorded->push_back(dome);
  }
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
  std::vector<std::filesystem::path> recorded = inputs;
  PieceScanOptions(piece, &options, &recorded);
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

scan::PhotoScanResult RunPhotoScanStep(const PieceLayout& piece, scan::PhotoOptions po, scan::ScanOptions options,
                                       const StepProgress& progress, const std::filesystem::path& model_dir) {
  const std::filesystem::path images = piece.photos();
  std::vector<std::filesystem::path> recorded;
  if (std::filesystem::is_directory(images))
    for (const auto& entry : std::filesystem::directory_iterator(images))
      if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') recorded.push_back(entry.path());
  if (recorded.empty())
    throw Error(images.string() + " holds no photos; put the photos of the mirror there (markers on the clamp ring, "
                "every photo showing the ring)");
  std::sort(recorded.begin(), recorded.end());
  if (progress) {
    for (const std::string& w : internal::StaleUpstreamWarnings(piece, "scan")) progress("warning: " + w);
  }
  PieceScanOptions(piece, &options, &recorded);
  // The die is known: the rim the photos show is checked against it.
  if (!(options.die_diameter_mm > 0) && std::filesystem::exists(piece.press_config())) {
    options.die_diameter_mm = press::LoadPressConfig(piece.press_config()).die_diameter_mm;
    recorded.push_back(piece.press_config());
    if (progress) progress("die diameter " + Str(options.die_diameter_mm) + " mm (press.json)");
  }
  po.die_diameter_mm = options.die_diameter_mm;
  if (progress && !options.progress) options.progress = progress;
  if (progress && !po.progress) po.progress = progress;
  StepRecord record = MakeStepRecord(piece, "scan", recorded);
  const scan::PhotoScanResult r = scan::RunPhotoScan(images, model_dir, piece.scan(), po, options);
  record.options = {{"reference", options.reference}, {"canonical", true}, {"photos", true},
                    {"die_diameter_mm", options.die_diameter_mm}, {"matcher", po.matcher}};
  record.results = {{"points_in", r.scan.points_in},
                    {"points_used", r.scan.points_used},
                    {"fit_rms_mm", r.scan.fit.rms_mm},
                    {"sphere_radius_mm", r.scan.fit.sphere_radius_mm},
                    {"mm_per_unit", r.photos.mm_per_unit},
                    {"mm_per_unit_error", r.photos.mm_per_unit_error},
                    {"markers", r.photos.markers},
                    {"reference_rms_mm", r.scan.has_reference ? nlohmann::json(r.scan.reference_rms_mm) : nlohmann::json(nullptr)}};
  record.warnings = r.scan.warnings;
  WriteStepRecord(piece.scan(), record);
  return r;
}

}  // namespace anamorph::piece
