#pragma once
// Internal: the one CGAL kernel and surface-mesh type of the fab module, and
// conversions from and to mesh::TriMesh. Only fab/src files include this.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab::internal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

// A polygon soup as CGAL's soup functions want it (polygons are index vectors).
struct Soup {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
};

std::vector<Point> ToPoints(const mesh::TriMesh& mesh);
Soup ToSoup(const mesh::TriMesh& mesh);
mesh::TriMesh SoupToTriMesh(const Soup& soup);

// Orients the soup (duplicating non-manifold vertices where needed) and builds
// a surface mesh. Returns the number of vertices CGAL had to duplicate.
std::size_t OrientedSurfaceMesh(Soup soup, SurfaceMesh& out);

// Requires a combinatorial 2-manifold input (as produced by fab's own steps).
SurfaceMesh ToSurfaceMesh(const mesh::TriMesh& mesh);
mesh::TriMesh FromSurfaceMesh(const SurfaceMesh& sm);

// Removes zero-area faces (collapsing their short edges or flipping), as left
// by corefinement with inexact constructions. Returns the faces removed.
// Defined in repair_solid.cpp, the one file that instantiates CGAL's repair.
std::size_t RemoveDegenerateFaces(SurfaceMesh& sm);

}  // namespace anamorph::fab::internal
