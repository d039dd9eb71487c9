#include "anamorph/fab/measure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "anamorph/mesh/error.h"

namespace anamorph::fab {

double SurfaceArea(const mesh::TriMesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

void OverhangOptions::Check() const {
  if (!build_direction.allFinite() || build_direction.norm() < 1e-12) {
    throw Error("overhang.build_direction = (" + Str(build_direction.x()) + ", " +
                Str(build_direction.y()) + ", " + Str(build_direction.z()) +
                "): must be a non-zero finite vector");
  }
  if (!(angle_deg > 0.0 && angle_deg < 90.0)) {
    throw Error("overhang.angle_deg = " + Str(angle_deg) + ": must be in (0, 90)");
  }
  if (!(plate_tolerance_mm >= 0.0)) {
    throw Error("overhang.plate_tolerance_mm = " + Str(plate_tolerance_mm) + ": must be >= 0");
  }
}

double OverhangArea(const mesh::TriMesh& mesh, const OverhangOptions& options, std::vector<bool>* overhanging) {
  options.Check();
  const Eigen::Vector3d up = options.build_direction.normalized();
  // Leaning more than angle_deg from vertical = normal within (90 - angle_deg) of straight down.
  const double cos_limit = std::sin(options.angle_deg * std::numbers::pi / 180.0);
  double lowest = std::numeric_limits<double>::infinity();
  for (int v = 0; v < mesh.NumVertices(); ++v) lowest = std::min(lowest, mesh.V.row(v).dot(up));
  if (overhanging) overhanging->assign(mesh.NumFaces(), false);
  double area = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double double_area = n.norm();
    if (double_area == 0.0) continue;
    // Downward-facing by more than the limit (cos of the angle to -up).
    if (-n.dot(up) / double_area <= cos_limit) continue;
    const double height = std::max({a.dot(up), b.dot(up), c.dot(up)}) - lowest;
    if (height <= options.plate_tolerance_mm) continue;
    area += 0.5 * double_area;
    if (overhanging) (*overhanging)[f] = true;
  }
  return area;
}

}  // namespace anamorph::fab
