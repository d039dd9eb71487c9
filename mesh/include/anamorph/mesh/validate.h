#pragma once
#include <string>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

struct ValidateOptions {
  bool allow_degenerate_faces = false;  // zero-area faces
};

// Throws anamorph::Error naming `what` (e.g. the file) and the first offending
// vertex or face: empty mesh, NaN/Inf coordinates, face index out of range,
// repeated index in a face, degenerate (zero-area) face, normals or colours
// whose row count differs from the vertices'.
void ValidateMesh(const TriMesh& mesh, const std::string& what, const ValidateOptions& options = {});

}  // namespace anamorph::mesh
