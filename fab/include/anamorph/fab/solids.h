#pragma once
// Closed, outward-wound cutting tools for the booleans.
#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

// Cylinder of `radius` from centre `a` to centre `b`, a regular `segments`-gon
// with capped ends (triangle fans around a centre vertex).
mesh::TriMesh MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments = 48);

// Axis-aligned box from `lo` to `hi` (12 triangles).
mesh::TriMesh MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

}  // namespace anamorph::fab
