#pragma once
// Is the mirror a height field in a fit frame, and if not, which frame makes
// it one?
//
// Check: the points, in frame coordinates, are binned on (x, y) cells (about
// 16 points per cell); a cell with >= 8 points holds several surface heights
// when its sorted heights have a gap wider than max(2 mm, 3 cells) with at
// least max(3, 20 %) of its points on either side (fold-over), or when their
// 10-90 % spread exceeds max(2 mm, 6 cells) (a near-vertical wall, slope above
// about 80 deg). The folded fraction is the share of such cells.
//
// Frame choice (fallback): when the least-variance (PCA) axis leaves more than
// `max_folded_fraction` of the cells folded, the other PCA axes, the `up`
// hint, the axis from the best-fit sphere's centre through the points'
// centroid, and tilts of 10-45 deg around the best of these are tried. A
// single-valued axis beats a folded one; among single-valued axes the one
// with the largest projected area wins (the surface seen most face-on, so
// the gentlest slopes); among folded ones the fewest folded cells.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct FoldCheck {
  int cells = 0;   // cells with >= 8 points
  int folded = 0;  // of them, holding several heights
  double Fraction() const { return cells ? static_cast<double>(folded) / cells : 0.0; }
};

// Q: points in frame coordinates (z = height). *folded_points (optional):
// 1 for points in folded cells.
FoldCheck CheckHeightField(const Points& Q, std::vector<char>* folded_points = nullptr);

struct FitAxis {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, world frame, facing `up`
  double folded_fraction = 0;      // along `axis`
  double pca_folded_fraction = 0;  // along the least-variance axis
  double tilt_deg = 0;             // angle between `axis` and the least-variance axis
  bool height_field = true;        // folded_fraction <= max_folded_fraction
};

// P: world points (at least 50). The least-variance axis when it is a height
// field, else the fallback search above.
FitAxis ChooseFitAxis(const Points& P, const Eigen::Vector3d& up, double max_folded_fraction = 0.02);

}  // namespace anamorph::scan
