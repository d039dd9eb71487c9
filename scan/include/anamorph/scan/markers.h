#pragma once
// Reference markers exported by scanners: file import/export and the rigid
// alignment of two scans from the markers they share.
//
// Marker file (text, one per scan): one marker per line, `id,x,y,z`, fields
// separated by commas, semicolons, tabs or spaces; `#` starts a comment line;
// a first line whose coordinates are not numbers (`id,x,y,z`) is a header.
// The id is any text without separators, the same in every scan that sees the
// marker; x y z is the marker centre in the scan's own frame, in the scan
// file's length unit.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

// A header or comments alone give no markers. Throws anamorph::Error naming
// the file and line for: a missing or empty (0-line) file, a line without
// exactly 4 fields, a coordinate that is not a finite number, a repeated id.
// Coordinates are multiplied by scale_to_mm.
std::vector<Marker> LoadMarkers(const std::filesystem::path& path, double scale_to_mm = 1.0);

// Writes the marker file (with a header line) atomically.
void SaveMarkers(const std::filesystem::path& path, const std::vector<Marker>& markers);

struct MarkerAlignment {
  int shared = 0;                 // ids present in both sets
  bool ok = false;                // >= 3 shared markers, not (nearly) collinear
  Eigen::Isometry3d fixed_from_moving = Eigen::Isometry3d::Identity();
  double rms_mm = 0;              // residual of the shared markers after the fit
  std::string worst_id;           // marker with the largest residual
  double worst_mm = 0;
};

// Least-squares rigid motion (no scale; SVD, Kabsch) mapping `moving`
// markers onto the `fixed` ones with the same id. Collinear sets (second
// principal extent below min_spread_mm) leave a rotation free: ok = false.
MarkerAlignment AlignMarkers(const std::vector<Marker>& moving, const std::vector<Marker>& fixed,
                             double min_spread_mm = 10.0);

}  // namespace anamorph::scan
