#include <cstdio>
#include <string>

#include "anamorph/optics/stereo_placement.h"

namespace anamorph::optics {

std::string StereoVerticesCsv(const StereoPlacement& stereo, const mesh::Vertices& placed) {
  std::string csv = "vertex,realisable,residual_mm,disparity_arcmin,depth_error_mm\n";
  char row[160];
  for (int v = 0; v < static_cast<int>(stereo.realisable.size()); ++v) {
    if (stereo.realisable[v]) {
      const double depth_error = (placed.row(v) - stereo.position.row(v)).norm();
      std::snprintf(row, sizeof row, "%d,1,%.6g,%.6g,%.6g\n", v, stereo.residual_mm[v], stereo.disparity_arcmin[v],
                    depth_error);
    } else if (stereo.unserved[v]) {
      std::snprintf(row, sizeof row, "%d,0,,,\n", v);
    } else {
      continue;
    }
    csv += row;
  }
  return csv;
}

}  // namespace anamorph::optics
