#pragma once
// Closed, outward-wound cutting tools for the booleans.
#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

// Cylinder of `radius` from centre `a` to centre `b`, a regular `segments`-gon
// with capped ends (triangle fans around a centre vertex).
mesh::TriMesh MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments = 48);

// Boxes: mesh::MakeBox (anamorph/mesh/primitives.h).

}  // namespace anamorph::fab
