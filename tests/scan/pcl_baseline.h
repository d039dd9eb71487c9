#pragma once
// The standard PCL pipeline the issue compares against: MLS smoothing, greedy
// projection triangulation, normals from the triangles.
#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan::testing {

// points: registered mirror points (mm). Returns the triangulated mesh with
// area-weighted vertex normals from its triangles.
mesh::TriMesh PclBaselineMesh(const Points& points, double voxel_mm, double mls_radius_mm);

}  // namespace anamorph::scan::testing
