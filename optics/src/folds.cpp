#include "anamorph/optics/folds.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "anamorph/optics/mesh_scene.h"

namespace anamorph::optics {

FoldReport FindFolds(const mesh::TriMesh& mesh) {
  FoldReport report;
  if (mesh.NumFaces() < 2) return report;
  const MeshScene scene(mesh);
  std::vector<std::vector<int>> crossed(mesh.NumFaces());
  tbb::parallel_for(0, mesh.NumFaces(), [&](int f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      const Eigen::Vector3d p = mesh.V.row(a).transpose(), q = mesh.V.row(b).transpose();
      const double length = (q - p).norm();
      if (!(length > 0)) continue;
      const Ray ray{p, (q - p) / length};
      // The ends of the segment touch the faces around a and b: stop short of
      // them by a relative margin that covers Embree's single precision.
      const double margin = 1e-4 * length;
      double t = margin;
      while (t < length - margin) {
        const std::optional<MeshHit> hit = scene.Intersect(ray, t, length - margin);
        if (!hit) break;
        const int g = hit->face;
        const bool touches_edge = mesh.F(g, 0) == a || mesh.F(g, 1) == a || mesh.F(g, 2) == a || mesh.F(g, 0) == b ||
                                  mesh.F(g, 1) == b || mesh.F(g, 2) == b;
        // Crossing the inside, not grazing the other face's border.
        const double w = 1 - hit->u - hit->v, inner = std::min({hit->u, hit->v, w});
        if (!touches_edge && g != f && inner > 1e-4) crossed[f].push_back(g);
        t = hit->t + margin;
      }
    }
  });
  std::vector<char> folded(mesh.NumFaces(), 0);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    std::sort(crossed[f].begin(), crossed[f].end());
    crossed[f].erase(std::unique(crossed[f].begin(), crossed[f].end()), crossed[f].end());
    for (int g : crossed[f]) {
      report.crossings.emplace_back(f, g);
      folded[f] = folded[g] = 1;
    }
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    if (folded[f]) report.folded_faces.push_back(f);
  }
  return report;
}

}  // namespace anamorph::optics
