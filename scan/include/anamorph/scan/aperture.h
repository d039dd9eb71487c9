#pragma once
// The aperture of a mirror from the footprint of its points in the mirror
// frame (x, y): a disk or a rectangle, whichever the points fill.
//
// Candidates: the disk about the given centre (or the centroid) whose radius
// holds 99.9 % of the points (or the given radius), and the smallest-area
// rectangle (any orientation) between the 0.1 % and 99.9 % quantiles of the
// points along its sides. Coverage = fraction of the shape's grid cells
// (1/60 of its extent) holding a point. "auto" takes the rectangle when it is
// well filled (coverage >= 0.85) and fills it clearly better than the disk
// does (by >= 0.15), else the disk: a round mirror with holes or a missing
// scan sector stays round.
#include <Eigen/Core>
#include <limits>
#include <string>

namespace anamorph::scan {

struct ApertureOptions {
  std::string shape = "auto";  // "auto", "round" or "rectangle"
  double radius_mm = 0;        // > 0: disk radius (else from the points)
  // Disk centre; NaN: the centroid of the points.
  Eigen::Vector2d center = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  void Check() const;
};

struct Aperture {
  std::string shape = "round";     // chosen: "round" or "rectangle"
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // of the chosen shape
  double radius_mm = 0;            // disk candidate
  Eigen::Vector2d disk_center = Eigen::Vector2d::Zero();
  double half_x_mm = 0, half_y_mm = 0;  // rectangle candidate: half sides
  double angle = 0;                     // its x side from the frame's x axis, rad in [0, pi/2)
  Eigen::Vector2d rect_center = Eigen::Vector2d::Zero();
  double disk_coverage = 0, rect_coverage = 0;
};

// xy: at least 10 points. Throws anamorph::Error for invalid options.
Aperture FitAperture(const Eigen::MatrixX2d& xy, const ApertureOptions& options = {});

}  // namespace anamorph::scan
