#pragma once
// Corners stored per triangle (STL) merged into shared vertices.
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// corners: 3 per triangle, in order. Corners at exactly the same position
// become one vertex. Throws anamorph::Error starting with `what` and naming
// the triangle if a corner is NaN or infinite.
TriMesh WeldCorners(const std::vector<Eigen::Vector3d>& corners, const std::string& what);

}  // namespace anamorph::mesh
