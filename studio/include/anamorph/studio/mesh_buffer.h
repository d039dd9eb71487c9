#pragma once
// Meshes for the page's 3D view as one binary block it reads straight into
// three.js buffers: "AMSH", uint32 vertex count, uint32 face count, then
// float32 x,y,z per vertex and uint32 a,b,c per face, all little-endian.
#include <string>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::studio {

std::string EncodeMeshBuffer(const mesh::TriMesh& mesh);

}  // namespace anamorph::studio
