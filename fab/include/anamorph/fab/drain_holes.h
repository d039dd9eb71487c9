#pragma once
// Drain / investment holes through the wall of a hollow casting, cut as real
// booleans so the result stays a valid solid.
#include <Eigen/Core>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct DrainHoleOptions {
  // One vertical hole from the lowest point of every cavity down through the
  // wall. Default true.
  bool at_lowest_points = true;
  // Further holes at these points (snapped to the nearest outer-surface
  // vertex), drilled along the inward surface normal.
  std::vector<Eigen::Vector3d> positions;
  double diameter_mm = 6.0;  // default 6 mm
  int segments = 48;         // sides of the cutting cylinder
  void Check() const;
};

struct DrainHole {
  Eigen::Vector3d position;   // on the cavity (automatic) or the outer surface (given)
  Eigen::Vector3d direction;  // unit, the way the drill travels
  double diameter_mm = 0.0;
  bool automatic = false;
};

// Cuts the holes out of `shell` (= outer + cavity of a Hollow result).
mesh::TriMesh CutDrainHoles(const mesh::TriMesh& shell, const mesh::TriMesh& outer, const mesh::TriMesh& cavity,
                            double wall_mm, const DrainHoleOptions& options, std::vector<DrainHole>* holes);

}  // namespace anamorph::fab
