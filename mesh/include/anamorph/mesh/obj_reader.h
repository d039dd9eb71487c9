#pragma once
// Bounds-checked Wavefront OBJ reader: `v x y z` and `f` lines (corners
// `i`, `i/t`, `i//n`, `i/t/n`, negative indices count from the end; polygons
// are split into a fan of triangles). Normals (`vn`) are kept when every
// corner names one. Other statements (vt, g, o, s, usemtl, mtllib, l, p) are
// skipped. The file's vertices are kept in their order (OBJ shares them by
// index already).
#include <string>
#include <string_view>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Throws anamorph::Error starting with `what` and naming the line for a
// value that is not a number, a face with fewer than 3 corners or a corner
// that refers to a vertex or normal the file does not have.
TriMesh ReadObj(std::string_view data, const std::string& what);

}  // namespace anamorph::mesh
