// Apart from the zone evaluation, so that reading an installation (and its
// fuzz harness) needs no tracer.
#include "anamorph/optics/viewing_zone_options.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {

Eigen::Vector3d ViewingZoneGrid::Offset(int i, int j, int k) const {
  const Eigen::Vector3i index(i, j, k);
  Eigen::Vector3d offset;
  for (int a = 0; a < 3; ++a) {
    // Exactly 0 at the centre, so the centre point is the design eye itself.
    const int from_centre = 2 * index[a] - (points[a] - 1);
    offset[a] = points[a] == 1 ? 0.0 : half_extent_mm[a] * from_centre / (points[a] - 1);
  }
  return offset;
}

void ViewingZoneGrid::Check(const std::string& where) const {
  static const char* kAxes[] = {"horizontal", "vertical", "depth"};
  const std::string extent = "[" + Str(half_extent_mm.x()) + ", " + Str(half_extent_mm.y()) + ", " + Str(half_extent_mm.z()) + "]";
  for (int a = 0; a < 3; ++a) {
    if (!(half_extent_mm[a] >= 0 && half_extent_mm[a] <= 10000)) {
      throw Error(where + ".half_extent_mm = " + extent + ": the " + kAxes[a] +
                  " half extent must be in [0, 10000] mm (0 keeps the eye on that axis)");
    }
  }
  const std::string counts = "[" + std::to_string(points.x()) + ", " + std::to_string(points.y()) + ", " +
                             std::to_string(points.z()) + "]";
  for (int a = 0; a < 3; ++a) {
    if (points[a] < 1 || points[a] > 31 || points[a] % 2 == 0) {
      throw Error(where + ".points = " + counts + ": the " + kAxes[a] +
                  " count must be odd and in 1..31, so the design eye is the centre point");
    }
  }
}

Eigen::Vector2i ViewingZoneOptions::RenderSize(int verification_width, int verification_height) const {
  if (width > 0 && height > 0) return {width, height};
  const int longer = std::max(verification_width, verification_height);
  if (longer <= kDefaultZoneSide) return {verification_width, verification_height};
  const double scale = double(kDefaultZoneSide) / longer;
  return {std::max(8, static_cast<int>(std::lround(verification_width * scale))),
          std::max(8, static_cast<int>(std::lround(verification_height * scale)))};
}

void ViewingZoneOptions::Check(const std::string& where) const {
  grid.Check(where);
  if ((width == 0) != (height == 0)) {
    throw Error(where + ".width x height = " + std::to_string(width) + " x " + std::to_string(height) +
                ": give both or neither (neither: the verification size, at most " + std::to_string(kDefaultZoneSide) +
                " on the longer side)");
  }
  if (width != 0 && (width < 8 || width > 16384)) {
    throw Error(where + ".width = " + std::to_string(width) + ": must be in 8..16384");
  }
  if (height != 0 && (height < 8 || height > 16384)) {
    throw Error(where + ".height = " + std::to_string(height) + ": must be in 8..16384");
  }
  if (floor_z_mm && !std::isfinite(*floor_z_mm)) throw Error(where + ".floor_z_mm = " + Str(*floor_z_mm) + ": must be finite");
}

}  // namespace anamorph::optics
