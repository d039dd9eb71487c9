#pragma once
// Closest-point distances between surfaces (CGAL AABB tree), used for the
// Hausdorff distance of a repair and for wall thickness.
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct SamplingOptions {
  // Points on each triangle lie on a barycentric grid with about this spacing,
  // plus every vertex. Default 0.1 mm.
  double spacing_mm = 0.1;
  // The spacing grows until the sample count stays below this. Default 2M.
  int max_samples = 2'000'000;
  void Check() const;
};

// Points on the surface of `mesh` (vertices, then grid points inside faces).
mesh::Vertices SampleSurface(const mesh::TriMesh& mesh, const SamplingOptions& options);

// Distance from each point to the closest point of the triangles of `surface`.
// Runs in parallel (TBB).
std::vector<double> DistancesToSurface(const mesh::Vertices& points, const mesh::TriMesh& surface);

// Symmetric Hausdorff distance estimated from surface samples of both meshes
// (a lower bound, short of the true value by at most about the sample spacing).
double HausdorffDistance(const mesh::TriMesh& a, const mesh::TriMesh& b, const SamplingOptions& options = {});

}  // namespace anamorph::fab
