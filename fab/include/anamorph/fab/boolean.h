#pragma once
// Exact-predicate booleans of closed solids (CGAL corefinement).
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

// a minus b. Both must be closed, self-intersection free and bound a volume;
// throws anamorph::Error naming `what` when CGAL cannot compute the result.
mesh::TriMesh Difference(const mesh::TriMesh& a, const mesh::TriMesh& b, const char* what = "boolean difference");

}  // namespace anamorph::fab
