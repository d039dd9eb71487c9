#pragma once
// Internal: CGAL's does_bound_a_volume for an indexed mesh, exact, without
// building a CGAL surface mesh.
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "cgal_mesh.h"
#include "anamorph/mesh/analyse_edges.h"

namespace anamorph::fab::internal {

// Requires a closed, 2-manifold, consistently wound mesh without
// self-intersections or degenerate faces (`topology` from AnalyseEdges). True
// when its shells nest as a volume's boundary must: each shell's orientation
// alternates with its nesting depth, the outermost ones all alike. As in CGAL,
// a single shell passes either way round (the caller checks the sign of the
// volume).
bool BoundsVolume(const std::vector<Point>& points, const mesh::Faces& F, const mesh::EdgeTopology& topology);

}  // namespace anamorph::fab::internal
