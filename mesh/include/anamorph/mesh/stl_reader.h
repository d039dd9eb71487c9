#pragma once
// Bounds-checked STL reader, ASCII and binary. STL stores three corners per
// triangle; corners at the same position are merged into one vertex.
#include <string>
#include <string_view>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Binary when the 84-byte header's triangle count matches the file length
// (or the file does not start with "solid"), ASCII otherwise. Throws
// anamorph::Error starting with `what` for a count the length does not hold,
// a facet without three vertices, a value that is not a number, or a NaN/Inf
// corner (naming the triangle).
TriMesh ReadStl(std::string_view data, const std::string& what);

}  // namespace anamorph::mesh
