#pragma once
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Area-weighted vertex normals (sum of unnormalised face normals), unit length;
// a vertex with no incident face of non-zero area gets (0, 0, 0).
// V: #V x 3, F: #F x 3 -> #V x 3.
Vertices VertexNormals(const Vertices& V, const Faces& F);

}  // namespace anamorph::mesh
