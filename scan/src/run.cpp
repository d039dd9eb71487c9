// The command entry points: files in, outputs written only when every step
// succeeded (mesh/staging_dir.h).
#include <nlohmann/json.hpp>

#include <utility>

#include "anamorph/mesh/atomic_file.h"

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/staging_dir.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::scan {
namespace fs = std::filesystem;

ScanResult RunScan(const std::vector<fs::path>& inputs, const fs::path& out_dir, const ScanOptions& o) {
  o.Check();
  if (inputs.empty()) throw Error("scan: give at least one scan file");
  std::vector<PointCloud> scans;
  std::vector<std::string> names, warnings;
  if (!o.marker_files.empty() && o.marker_files.size() != inputs.size())
    throw Error("scan: " + std::to_string(o.marker_files.size()) + " marker files for " + std::to_string(inputs.size()) +
                " scans; give one per scan, in the scans' order ('-' for a scan without markers)");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    ImportSummary is;
    scans.push_back(LoadScan(inputs[i], o.import, &is));
    if (!is.warning.empty()) warnings.push_back(is.warning);
    names.push_back(inputs[i].string());
    if (!o.marker_files.empty() && !o.marker_files[i].empty() && o.marker_files[i] != "-")
      scans.back().markers = LoadMarkers(o.marker_files[i], is.scale_to_mm);  // the scan's unit
  }
  ScanResult r = ProcessScans(std::move(scans), o);
  r.warnings.insert(r.warnings.begin(), warnings.begin(), warnings.end());
  StagingDir stage(out_dir);
  WriteScanOutputs(stage.path(), r, names, o);
  stage.Commit();
  return r;
}

PhotoScanResult RunPhotoScan(const fs::path& images, const fs::path& model_dir, const fs::path& out_dir,
                             const PhotoOptions& po, const ScanOptions& so) {
  po.Check();
  so.Check();
  // The COLMAP workspace is built inside the staging folder: on failure
  // nothing is left behind, on success it becomes DIR/colmap.
  StagingDir stage(out_dir);
  PhotoScanResult r;
  r.photos = model_dir.empty() ? ReconstructPhotos(images, stage.path() / "colmap", po)
                               : ImportPhotoModel(model_dir, images, po);
  ScanOptions o = so;
  o.registration.assume_aligned = true;  // one cloud
  o.segment.link_spacings = po.link_spacings;
  r.scan = ProcessScans({r.photos.cloud}, o);
  CheckPhotoScan(r.photos, r.scan, o);
  const std::vector<std::string> inputs = {model_dir.empty() ? images.string() : model_dir.string()};
  WriteScanOutputs(stage.path(), r.scan, inputs, o);
  // summary.json with the photos' section added.
  nlohmann::json summary = nlohmann::json::parse(SummaryJson(r.scan, inputs, o));
  summary["photos"] = nlohmann::json::parse(PhotoSummaryJson(r.photos, po));
  WriteTextAtomically(stage.path() / "summary.json", summary.dump(2) + "\n");
  SaveScan(stage.path() / "photo_points.ply", r.photos.cloud);
  stage.Commit();
  return r;
}

}  // namespace anamorph::scan
