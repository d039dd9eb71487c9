#include "anamorph/fab/drain_holes.h"

#include <algorithm>
#include <limits>

#include "anamorph/fab/boolean.h"
#include "anamorph/fab/solids.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/vertex_normals.h"
#include "anamorph/mesh/analyse_edges.h"

namespace anamorph::fab {

void DrainHoleOptions::Check() const {
  if (!(diameter_mm > 0.0)) throw Error("holes.diameter_mm = " + Str(diameter_mm) + ": must be > 0");
  if (segments < 8) throw Error("holes.segments = " + std::to_string(segments) + ": must be >= 8");
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) throw Error("holes.positions[" + std::to_string(i) + "]: must be finite");
  }
}

mesh::TriMesh CutDrainHoles(const mesh::TriMesh& shell, const mesh::TriMesh& outer, const mesh::TriMesh& cavity,
                            double wall_mm, const DrainHoleOptions& options, std::vector<DrainHole>* holes) {
  options.Check();
  std::vector<DrainHole> placed;
  const double d = options.diameter_mm;
  if (options.at_lowest_points && cavity.NumFaces() > 0) {
    const mesh::EdgeTopology parts = mesh::AnalyseEdges(cavity.F, cavity.NumVertices());
    std::vector<int> vertex_part(cavity.NumVertices(), -1);
    for (int f = 0; f < cavity.NumFaces(); ++f)
      for (int k = 0; k < 3; ++k) vertex_part[cavity.F(f, k)] = parts.face_component[f];
    for (int c = 0; c < parts.components; ++c) {
      // Lowest z, then among the vertices within 0.1 mm of it the one nearest
      // their centroid (a flat floor gets its hole in the middle).
      double low = std::numeric_limits<double>::infinity();
      for (int v = 0; v < cavity.NumVertices(); ++v)
        if (vertex_part[v] == c) low = std::min(low, cavity.V(v, 2));
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      int count = 0;
      for (int v = 0; v < cavity.NumVertices(); ++v)
        if (vertex_part[v] == c && cavity.V(v, 2) <= low + 0.1) {
          centroid += cavity.V.row(v).transpose();
          ++count;
        }
      centroid /= std::max(count, 1);
      int best = -1;
      double best_distance = std::numeric_limits<double>::infinity();
      for (int v = 0; v < cavity.NumVertices(); ++v)
        if (vertex_part[v] == c && cavity.V(v, 2) <= low + 0.1) {
          const double dist = (cavity.V.row(v).transpose() - centroid).squaredNorm();
          if (dist < best_distance) best_distance = dist, best = v;
        }
      if (best < 0) continue;
      placed.push_back({cavity.V.row(best).transpose(), -Eigen::Vector3d::UnitZ(), d, true});
    }
  }
  if (!options.positions.empty()) {
    const mesh::Vertices normals = mesh::VertexNormals(outer.V, outer.F);
    for (const Eigen::Vector3d& p : options.positions) {
      int best = 0;
      (outer.V.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
      const Eigen::Vector3d n = normals.row(best).transpose();
      if (n.norm() < 0.5) continue;
      placed.push_back({outer.V.row(best).transpose(), -n, d, false});
    }
  }
  mesh::TriMesh result = shell;
  for (const DrainHole& hole : placed) {
    Eigen::Vector3d from, to;
    if (hole.automatic) {
      // From just inside the cavity down through the wall and beyond.
      from = hole.position - hole.direction * std::min(wall_mm, d) * 0.5;
      to = hole.position + hole.direction * (wall_mm + std::max(wall_mm, d));
    } else {
      // From outside the surface in through the wall into the cavity.
      from = hole.position - hole.direction * std::max(wall_mm, d);
      to = hole.position + hole.direction * (wall_mm + std::min(wall_mm, d) * 0.5);
    }
    result = Difference(result, MakeCylinder(from, to, 0.5 * d, options.segments), "drain hole");
  }
  if (holes) *holes = placed;
  return result;
}

}  // namespace anamorph::fab
