#pragma once
#include <Eigen/Geometry>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Axis-aligned box of the vertices (empty box for an empty mesh).
Eigen::AlignedBox3d BoundingBox(const Vertices& V);

}  // namespace anamorph::mesh
