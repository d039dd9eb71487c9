#pragma once
// Wall thickness of a hollow casting from closest-point distances between its
// outer surface and its cavity surface.
#include <Eigen/Core>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct WallThicknessOptions {
  // Vertices of both surfaces are sampled, evenly thinned to at most this
  // many in total. Default 400000.
  int max_samples = 400'000;
  int histogram_bins = 24;  // default 24
  void Check() const;
};

struct WallThickness {
  int samples = 0;
  double min_mm = 0.0, median_mm = 0.0, mean_mm = 0.0, max_mm = 0.0;
  Eigen::Vector3d thinnest_at = Eigen::Vector3d::Zero();  // sample of the minimum
  // histogram_bins + 1 edges from min to min(max, 3 x median); the last bin
  // also counts every sample above its upper edge.
  std::vector<double> bin_edges_mm;
  std::vector<int> bin_counts;
};

// For each outer-surface sample the distance to the nearest cavity point, and
// for each cavity sample the distance to the nearest outer point.
WallThickness MeasureShellWall(const mesh::TriMesh& outer, const mesh::TriMesh& cavity,
                               const WallThicknessOptions& options = {});

}  // namespace anamorph::fab
