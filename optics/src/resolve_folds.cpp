#include "anamorph/optics/resolve_folds.h"

#include <algorithm>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {
namespace {

// Vertex neighbours by the faces' edges, each list sorted and unique.
std::vector<std::vector<int>> VertexNeighbours(const mesh::TriMesh& m) {
  std::vector<std::vector<int>> next(m.NumVertices());
  for (int f = 0; f < m.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      next[m.F(f, k)].push_back(m.F(f, (k + 1) % 3));
      next[m.F(f, (k + 1) % 3)].push_back(m.F(f, k));
    }
  }
  for (auto& n : next) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return next;
}

// The vertices of the folded faces and `rings` edge rings around them.
std::vector<int> Neighbourhood(const mesh::TriMesh& m, const std::vector<int>& folded_faces,
                               const std::vector<std::vector<int>>& next, int rings) {
  std::vector<char> in(m.NumVertices(), 0);
  std::vector<int> front;
  for (int f : folded_faces) {
    for (int k = 0; k < 3; ++k) {
      if (!in[m.F(f, k)]) front.push_back(m.F(f, k));
      in[m.F(f, k)] = 1;
    }
  }
  std::vector<int> all = front;
  for (int r = 0; r < rings; ++r) {
    std::vector<int> grown;
    for (int v : front) {
      for (int w : next[v]) {
        if (!in[w]) grown.push_back(w);
        in[w] = 1;
      }
    }
    all.insert(all.end(), grown.begin(), grown.end());
    front.swap(grown);
  }
  std::sort(all.begin(), all.end());
  return all;
}

}  // namespace

void FoldResolutionOptions::Check() const {
  const auto fail = [](const std::string& field, const std::string& value, const std::string& rule) {
    throw Error("fold resolution: " + field + " = " + value + ": " + rule);
  };
  if (rounds < 0 || rounds > 100) fail("rounds", std::to_string(rounds), "must be in 0..100");
  if (iterations < 1 || iterations > 1000) fail("iterations", std::to_string(iterations), "must be in 1..1000");
  if (rings < 0 || rings > 20) fail("rings", std::to_string(rings), "must be in 0..20");
  if (!(min_distance_fraction > 0 && min_distance_fraction <= 1)) {
    fail("min_distance_fraction", Str(min_distance_fraction), "must be in (0, 1]");
  }
}

FoldResolution ResolveFolds(const VertexPaths& paths, const std::vector<std::uint8_t>& fixed,
                            const FoldResolutionOptions& options, const FoldCost& cost, mesh::TriMesh& deformed,
                            FoldReport& folds) {
  options.Check();
  const int n = deformed.NumVertices();
  if (static_cast<int>(paths.status.size()) != n || (!fixed.empty() && static_cast<int>(fixed.size()) != n)) {
    throw Error("ResolveFolds: the paths and the fixed flags must have one entry per vertex of the sculpture");
  }
  FoldResolution r;
  r.folded_faces_before = r.folded_faces_after = static_cast<int>(folds.folded_faces.size());
  r.crossings_before = r.crossings_after = static_cast<int>(folds.crossings.size());
  if (folds.folded_faces.empty() || options.rounds == 0) return r;

  // Where each movable vertex sits on its last ray, and how near the optic it may come.
  std::vector<double> along(n, 0), floor(n, 0);
  std::vector<char> movable(n, 0);
  for (int v = 0; v < n; ++v) {
    if (paths.status[v] != VertexStatus::kMapped || (!fixed.empty() && fixed[v])) continue;
    const Eigen::Vector3d o = paths.last_origin.row(v).transpose(), d = paths.last_direction.row(v).transpose();
    const Eigen::Vector3d p = deformed.V.row(v).transpose();
    along[v] = (p - o).dot(d);
    // Only a vertex that really sits on its ray (delta/mu placement) may slide along it.
    if (!(along[v] > 0) || (o + along[v] * d - p).norm() > 1e-6 * (1 + along[v])) continue;
    movable[v] = 1;
    floor[v] = options.min_distance_fraction * along[v];
  }
  const std::vector<std::vector<int>> next = VertexNeighbours(deformed);
  r.cost_before = r.cost_after = cost ? cost(deformed) : 0;
  const mesh::Vertices start = deformed.V;
  for (int round = 0; round < options.rounds && !folds.folded_faces.empty(); ++round) {
    const std::vector<int> active = Neighbourhood(deformed, folds.folded_faces, next, options.rings);
    const mesh::Vertices before = deformed.V;
    const std::vector<double> along_before = along;
    std::vector<double> smoothed = along;
    for (int it = 0; it < options.iterations; ++it) {
      // Jacobi steps: each vertex to its neighbours' mean, projected on its ray.
      std::vector<double> step(active.size());
      for (size_t k = 0; k < active.size(); ++k) {
        const int v = active[k];
        step[k] = smoothed[v];
        if (!movable[v] || next[v].empty()) continue;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (int w : next[v]) mean += deformed.V.row(w).transpose();
        mean /= static_cast<double>(next[v].size());
        const Eigen::Vector3d o = paths.last_origin.row(v).transpose(), d = paths.last_direction.row(v).transpose();
        step[k] = std::max(floor[v], (mean - o).dot(d));
      }
      for (size_t k = 0; k < active.size(); ++k) {
        const int v = active[k];
        if (!movable[v]) continue;
        smoothed[v] = step[k];
        deformed.V.row(v) = paths.last_origin.row(v) + smoothed[v] * paths.last_direction.row(v);
      }
    }
    // The whole step, else half, else a quarter: the first that lowers the
    // folded faces without raising the cost is kept.
    bool kept = false;
    for (double share = 1; share >= 0.25 && !kept; share /= 2) {
      for (int v : active) {
        if (!movable[v]) continue;
        along[v] = along_before[v] + share * (smoothed[v] - along_before[v]);
        deformed.V.row(v) = paths.last_origin.row(v) + along[v] * paths.last_direction.row(v);
      }
      FoldReport now = FindFolds(deformed);
      if (now.folded_faces.size() >= folds.folded_faces.size()) continue;
      const double now_cost = cost ? cost(deformed) : 0;
      if (cost && now_cost > r.cost_after) continue;
      folds = std::move(now);
      r.cost_after = now_cost;
      kept = true;
    }
    if (!kept) {
      deformed.V = before;
      along = along_before;
      break;
    }
    ++r.rounds;
  }
  r.folded_faces_after = static_cast<int>(folds.folded_faces.size());
  r.crossings_after = static_cast<int>(folds.crossings.size());
  for (int v = 0; v < n; ++v) r.moved_vertices += (deformed.V.row(v) - start.row(v)).squaredNorm() > 0;
  return r;
}

}  // namespace anamorph::optics
