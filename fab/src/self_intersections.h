#pragma once
// Internal: exact self-intersection test of an indexed triangle mesh, with
// CGAL's definition and count (PMP::self_intersections) but without building
// a CGAL surface mesh: a box-intersection broad phase per slab of space, run
// in parallel, and exact predicates on the candidate pairs only.
#include <cstddef>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "cgal_mesh.h"

namespace anamorph::fab::internal {

struct SelfIntersections {
  int degenerate_faces = 0;  // collinear corners (exact)
  std::size_t pairs = 0;     // pairs of non-degenerate faces that intersect
};

// Two faces intersect when their triangles do and the intersection is not
// just the edge or the vertex they share. Faces sharing two vertices are taken
// to share that edge, so the mesh must have no non-manifold edges (true for
// the combinatorial 2-manifolds ValidateSolid passes here). With
// `find_pairs` false only the degenerate faces are counted.
SelfIntersections FindSelfIntersections(const std::vector<Point>& points, const mesh::Faces& F, bool find_pairs);

}  // namespace anamorph::fab::internal
