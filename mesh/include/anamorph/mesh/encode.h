#pragma once
// A mesh as the bytes of a file, in memory (e.g. an HTTP response).
#include <string>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Binary little-endian PLY of the vertices (float32 x, y, z, in their order)
// and the triangles (uchar 3, int32 a, b, c); no normals (a reader computes
// them). Throws anamorph::Error starting with `what` when ValidateMesh
// refuses the mesh (degenerate faces are allowed; a mesh without faces is
// not, since a reader would take its vertices for a triangle soup).
std::string EncodeBinaryPly(const TriMesh& mesh, const std::string& what);

}  // namespace anamorph::mesh
