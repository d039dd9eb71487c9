#include "anamorph/optics/deform.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"

namespace anamorph::optics {

VertexPaths TraceVertexPaths(const OpticsScene& scene, const Eigen::Vector3d& eye, const mesh::TriMesh& target,
                             const TraceOptions& options) {
  options.Check();
  const int n = target.NumVertices();
  VertexPaths paths;
  paths.status.assign(n, VertexStatus::kDirect);
  paths.distance.assign(n, 0.0);
  paths.last_origin.setZero(n, 3);
  paths.last_direction.setZero(n, 3);
  paths.signature.assign(n, 0);
  paths.bounces.assign(n, 0);
  paths.reflections.assign(n, 0);
  paths.tir.assign(n, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d p = target.V.row(v);
      const Eigen::Vector3d to_p = p - eye;
      const double length = to_p.norm();
      if (!(length > 0)) {
        paths.status[v] = VertexStatus::kFailed;
        continue;
      }
      const TracedPath path = TracePath(scene, nullptr, Ray{eye, to_p / length}, length, options);
      if (!path.first_hit) continue;  // seen directly
      paths.status[v] = path.end == PathEnd::kMaxBounces ? VertexStatus::kMaxBounces
                        : path.end == PathEnd::kFailed   ? VertexStatus::kFailed
                                                         : VertexStatus::kMapped;
      paths.distance[v] = (p - *path.first_hit).norm();
      paths.last_origin.row(v) = path.last_origin.transpose();
      paths.last_direction.row(v) = path.last_direction.transpose();
      paths.signature[v] = path.signature;
      paths.bounces[v] = static_cast<std::uint8_t>(path.bounces);
      paths.reflections[v] = static_cast<std::uint8_t>(path.reflections);
      paths.tir[v] = path.tir;
    }
  });
  return paths;
}

void DeformOptions::Check() const {
  if (delta && !(*delta > 0 && std::isfinite(*delta))) {
    throw Error("deformation.delta = " + Str(*delta) + ": must be > 0 or \"auto\"");
  }
  if (!(mu > 0 && std::isfinite(mu))) throw Error("deformation.mu = " + Str(mu) + ": must be > 0");
}

DeformResult PlaceDeformedVertices(const mesh::TriMesh& target, const VertexPaths& paths, const DeformOptions& options) {
  options.Check();
  DeformResult result;
  const int n = target.NumVertices();
  result.total = n;
  result.diagonal = mesh::BoundingBox(target.V).diagonal().norm();
  auto placed = [&](int v) { return paths.status[v] == VertexStatus::kMapped || paths.status[v] == VertexStatus::kMaxBounces; };
  double d_min = std::numeric_limits<double>::infinity(), d_max = 0;
  for (int v = 0; v < n; ++v) {
    switch (paths.status[v]) {
      case VertexStatus::kMapped: ++result.mapped; break;
      case VertexStatus::kMaxBounces: ++result.mapped; ++result.max_bounces_hit; break;
      case VertexStatus::kDirect: ++result.unmapped; break;
      case VertexStatus::kFailed: ++result.unmapped; ++result.failed; break;
    }
    result.tir += paths.tir[v];
    if (placed(v)) {
      d_min = std::min(d_min, paths.distance[v]);
      d_max = std::max(d_max, paths.distance[v]);
    }
  }
  result.d_min = result.mapped > 0 ? d_min : 0;
  result.d_max = d_max;
  const double base = options.delta ? *options.delta * result.diagonal : result.d_min;
  result.mesh.V = target.V;  // normals of the target would be wrong for the deformed shape
  result.mesh.C = target.C;
  for (int v = 0; v < n; ++v) {
    if (!placed(v)) continue;
    const double s = base + options.mu * (paths.distance[v] - result.d_min);
    result.mesh.V.row(v) = paths.last_origin.row(v) + s * paths.last_direction.row(v);
  }
  // An odd number of reflections mirrors the image: flip those faces so the
  // surface stays outward (decided per face by its vertices' majority).
  result.mesh.F.resize(target.NumFaces(), 3);
  int kept = 0;
  for (int f = 0; f < target.NumFaces(); ++f) {
    Eigen::Vector3i face = target.F.row(f).transpose();
    int odd = 0, unplaced = 0;
    for (int k = 0; k < 3; ++k) {
      odd += placed(face[k]) && (paths.reflections[face[k]] % 2 == 1);
      unplaced += !placed(face[k]);
    }
    // A face whose corners took different paths (one through a lens, one
    // past it) would be stretched across the gap between the two images:
    // the surface tears there.
    const bool torn = (unplaced != 0 && unplaced != 3) || paths.signature[face[0]] != paths.signature[face[1]] ||
                      paths.signature[face[1]] != paths.signature[face[2]];
    if (torn) {
      ++result.torn_faces;
      continue;
    }
    if (options.unmapped == UnmappedPolicy::kDrop && unplaced > 0) {
      ++result.dropped_faces;
      continue;
    }
    if (odd >= 2) {
      std::swap(face[1], face[2]);
      ++result.flipped_faces;
    }
    result.mesh.F.row(kept++) = face.transpose();
  }
  result.mesh.F.conservativeResize(kept, 3);
  return result;
}

}  // namespace anamorph::optics
