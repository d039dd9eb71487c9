#pragma once
// Measures of a casting: area, overhang, mass.
#include <Eigen/Core>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

// Sum of triangle areas, mm^2.
double SurfaceArea(const mesh::TriMesh& mesh);

struct OverhangOptions {
  Eigen::Vector3d build_direction = Eigen::Vector3d::UnitZ();  // printer's up; need not be unit
  // A face overhangs when its outward normal is within (90 - angle) degrees of
  // straight down, i.e. the surface leans more than `angle_deg` from vertical
  // towards the plate. Default 45 degrees.
  double angle_deg = 45.0;
  // Faces this close to the lowest point (along the build direction) rest on
  // the plate and do not count. Default 0.05 mm.
  double plate_tolerance_mm = 0.05;
  void Check() const;
};

// Area (mm^2) of the overhanging faces; marks them in `overhanging` when given.
double OverhangArea(const mesh::TriMesh& mesh, const OverhangOptions& options,
                    std::vector<bool>* overhanging = nullptr);

// Grams for a volume in mm^3 and a density in g/cm^3.
inline double MassGrams(double volume_mm3, double density_g_cm3) { return volume_mm3 * density_g_cm3 / 1000.0; }

}  // namespace anamorph::fab
