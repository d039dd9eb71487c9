#pragma once
// Bounds-checked PCD reader (PCL's point cloud format, v0.7 and older):
// DATA ascii, binary and binary_compressed (LZF, field-major), with the
// fields x y z, optional normal_x normal_y normal_z and intensity; other
// fields (rgb, curvature, histograms, padding) are read past.
#include <string>
#include <string_view>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

// Throws anamorph::Error starting with `what` for a bad header (missing or
// inconsistent FIELDS/SIZE/TYPE/COUNT, WIDTH x HEIGHT != POINTS, no x y z), a
// point count the data cannot hold, a truncated or corrupt body, or a value
// that is not a number. NaN points are kept: the caller decides.
PointCloud ReadPcd(std::string_view data, const std::string& what);

}  // namespace anamorph::scan
