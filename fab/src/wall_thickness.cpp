#include "anamorph/fab/wall_thickness.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <numeric>

#include "anamorph/fab/distance.h"
#include "anamorph/mesh/error.h"

namespace anamorph::fab {

void WallThicknessOptions::Check() const {
  if (max_samples < 2) throw Error("wall.max_samples = " + std::to_string(max_samples) + ": must be >= 2");
  if (histogram_bins < 1) throw Error("wall.histogram_bins = " + std::to_string(histogram_bins) + ": must be >= 1");
}

namespace {

mesh::Vertices Thinned(const mesh::Vertices& V, int limit) {
  if (V.rows() <= limit) return V;
  mesh::Vertices out(limit, 3);
  for (int i = 0; i < limit; ++i) out.row(i) = V.row(static_cast<Eigen::Index>(static_cast<double>(i) * V.rows() / limit));
  return out;
}

}  // namespace

WallThickness MeasureShellWall(const mesh::TriMesh& outer, const mesh::TriMesh& cavity,
                               const WallThicknessOptions& options) {
  options.Check();
  if (outer.NumFaces() == 0 || cavity.NumFaces() == 0) throw Error("wall thickness: needs an outer and a cavity surface");
  // The samples are shared in proportion to the vertex counts (in floating
  // point: max_samples times a vertex count overflows an int).
  const double outer_share =
      static_cast<double>(outer.NumVertices()) / (outer.NumVertices() + cavity.NumVertices());
  const int outer_limit = std::max(1, static_cast<int>(options.max_samples * outer_share));
  const int cavity_limit = std::max(1, options.max_samples - outer_limit);
  const mesh::Vertices a = Thinned(outer.V, outer_limit), b = Thinned(cavity.V, cavity_limit);
  // Both directions at once: each builds its search tree on one thread.
  std::vector<double> d, e;
  tbb::parallel_invoke([&] { d = DistancesToSurface(a, cavity); }, [&] { e = DistancesToSurface(b, outer); });
  d.insert(d.end(), e.begin(), e.end());
  WallThickness out;
  out.samples = static_cast<int>(d.size());
  const auto lowest = std::min_element(d.begin(), d.end());
  const std::size_t at = static_cast<std::size_t>(lowest - d.begin());
  out.thinnest_at = at < static_cast<std::size_t>(a.rows()) ? a.row(static_cast<Eigen::Index>(at)).transpose()
                                                            : b.row(static_cast<Eigen::Index>(at - a.rows())).transpose();
  out.min_mm = *lowest;
  out.max_mm = *std::max_element(d.begin(), d.end());
  out.mean_mm = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
  std::vector<double> sorted = d;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  out.median_mm = sorted[sorted.size() / 2];
  const int bins = options.histogram_bins;
  // The last bin also takes the few far-off samples (solid regions too thin
  // for a cavity), so the range ends at three medians.
  const double top = std::min(out.max_mm, 3.0 * out.median_mm);
  const double width = std::max(top - out.min_mm, 1e-9) / bins;
  out.bin_edges_mm.resize(bins + 1);
  for (int i = 0; i <= bins; ++i) out.bin_edges_mm[i] = out.min_mm + i * width;
  out.bin_counts.assign(bins, 0);
  for (double x : d) out.bin_counts[std::min(bins - 1, static_cast<int>((x - out.min_mm) / width))]++;
  return out;
}

}  // namespace anamorph::fab
