#pragma once
// Bounds-checked PLY reader: ASCII, binary little- and big-endian.
//
// Understood elements: `vertex` (x y z, optional nx ny nz, red green blue,
// intensity), `face` (a list `vertex_indices` or `vertex_index`; polygons are
// split into a fan of triangles) and `tristrips` (a list `vertex_indices`,
// -1 restarts the strip; odd triangles of a strip swap their first two
// corners so every triangle keeps the strip's winding; the zero-area joining
// triangles of a strip are dropped). Other elements (edge, material, ...) are
// read past. Every count is checked against the bytes left before anything
// is allocated or read.
#include <string>
#include <string_view>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

struct PlyContents {
  TriMesh mesh;                          // V, F, and N/C when the file has them
  Eigen::VectorXd intensity;             // empty or #V
  // Elements other than vertex/face/tristrips that hold a list property:
  // surfaces this reader does not understand ("name (count)").
  std::vector<std::string> unknown_surface_elements;
};

struct PlyReadOptions {
  // Decode face and tristrips elements into triangles; false reads past them
  // (a point cloud import does not need them).
  bool read_faces = true;
};

// Throws anamorph::Error starting with `what` (e.g. "mesh file 'a.ply'") for
// a bad header, a count the file cannot hold, a truncated body, a value that
// is not a number, a face index outside the vertices, or a face element whose
// properties it does not understand (naming the element and property).
PlyContents ReadPly(std::string_view data, const std::string& what, const PlyReadOptions& options = {});

}  // namespace anamorph::mesh
