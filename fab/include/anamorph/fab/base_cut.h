#pragma once
// Optional flat base: everything below a horizontal plane is cut away
// (CGAL corefinement with a box), so the casting stands on a flat face.
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct BaseCutOptions {
  // Height of the cutting plane above the lowest point (mm); 0 = no cut. Default 0.
  double height_mm = 0.0;
  void Check() const;
};

// Returns the solid above the plane; `plane_z` receives the plane's height.
mesh::TriMesh CutBase(const mesh::TriMesh& solid, const BaseCutOptions& options, double* plane_z = nullptr);

}  // namespace anamorph::fab
