#pragma once
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Signed enclosed volume (divergence theorem); positive for a closed mesh
// whose faces wind counter-clockwise seen from outside. mm^3.
double SignedVolume(const Vertices& V, const Faces& F);

}  // namespace anamorph::mesh
