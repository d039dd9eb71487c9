#pragma once
// A mesh as the bytes of a file, in memory (e.g. an HTTP response), written by
// assimp's exporter as SaveMesh writes its files.
#include <string>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Binary little-endian PLY of the vertices (float32 x, y, z, in their order)
// and the triangles; normals and colours are left out (assimp 5.2's binary PLY
// exporter writes colours wrongly, see io.cpp; a reader can compute normals).
// Throws anamorph::Error starting with `what` when ValidateMesh refuses the
// mesh (degenerate faces are allowed; a mesh without faces is not, as assimp
// cannot write one) or assimp fails.
std::string EncodeBinaryPly(const TriMesh& mesh, const std::string& what);

}  // namespace anamorph::mesh
