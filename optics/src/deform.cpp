#include "anamorph/optics/deform.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "anamorph/mesh/analyse_edges.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/optics/stereo_placement.h"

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
  paths.entry.assign(n, -1);
  // Batches of neighbouring vertices (coherent rays) traced together; the
  // simple partitioner keeps the batches the same whatever the thread count.
  tbb::parallel_for(
      tbb::blocked_range<int>(0, n, 256),
      [&](const tbb::blocked_range<int>& range) {
        // Scratch kept per thread: warm memory, no allocation per batch (the
        // body runs to its end without waiting, so no other batch interleaves).
        thread_local std::vector<int> vertex;
        thread_local std::vector<Ray> rays;
        thread_local std::vector<double> lengths;
        thread_local std::vector<TracedPath> traced;
        vertex.clear();
        rays.clear();
        lengths.clear();
        for (int v = range.begin(); v != range.end(); ++v) {
          const Eigen::Vector3d to_p = target.V.row(v).transpose() - eye;
          const double length = to_p.norm();
          if (!(length > 0)) {
            paths.status[v] = VertexStatus::kFailed;
            continue;
          }
          vertex.push_back(v);
          rays.push_back(Ray{eye, to_p / length});
          lengths.push_back(length);
        }
        traced.resize(rays.size());  // TracePaths resets each entry
        TracePaths(scene, nullptr, rays, lengths, options, traced);
        for (size_t k = 0; k < traced.size(); ++k) {
          const int v = vertex[k];
          const TracedPath& path = traced[k];
          if (!path.first_hit) continue;  // seen directly
          paths.status[v] = path.end == PathEnd::kMaxBounces ? VertexStatus::kMaxBounces
                            : path.end == PathEnd::kFailed   ? VertexStatus::kFailed
                                                             : VertexStatus::kMapped;
          paths.distance[v] = (target.V.row(v).transpose() - *path.first_hit).norm();
          paths.last_origin.row(v) = path.last_origin.transpose();
          paths.last_direction.row(v) = path.last_direction.transpose();
          paths.signature[v] = path.signature;
          paths.bounces[v] = static_cast<std::uint8_t>(path.bounces);
          paths.reflections[v] = static_cast<std::uint8_t>(path.reflections);
          paths.tir[v] = path.tir;
          paths.entry[v] = static_cast<std::int16_t>(path.bounces > 0 ? path.events[0].element : -1);
        }
      },
      tbb::simple_partitioner());
  return paths;
}

double FaceStretch(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& a2,
                   const Eigen::Vector3d& b2, const Eigen::Vector3d& c2) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const double l1 = e1.norm();
  if (!(l1 > 0)) return 0;
  const Eigen::Vector3d x = e1 / l1;
  const Eigen::Vector3d y_raw = e2 - e2.dot(x) * x;
  const double h = y_raw.norm();
  if (!(h > 1e-12 * l1)) return 0;
  // Target edges in the triangle's own orthonormal frame, and the deformed edges.
  Eigen::Matrix2d target;
  target << l1, e2.dot(x), 0, h;
  Eigen::Matrix<double, 3, 2> deformed;
  deformed.col(0) = b2 - a2;
  deformed.col(1) = c2 - a2;
  const Eigen::Matrix<double, 3, 2> jacobian = deformed * target.inverse();
  const Eigen::Matrix2d gram = jacobian.transpose() * jacobian;
  // Largest eigenvalue of the 2x2 symmetric Gram matrix.
  const double mean = 0.5 * (gram(0, 0) + gram(1, 1));
  const double spread = std::sqrt(0.25 * (gram(0, 0) - gram(1, 1)) * (gram(0, 0) - gram(1, 1)) + gram(0, 1) * gram(0, 1));
  return std::sqrt(std::max(0.0, mean + spread));
}

namespace {

// Whether the eye's view of `point` is blocked by an optic (the point lies in
// the optics' shadow).
bool Shadowed(const OpticsScene& scene, const Eigen::Vector3d& eye, const Eigen::Vector3d& point) {
  const Eigen::Vector3d to = point - eye;
  const double length = to.norm();
  if (!(length > 0)) return false;
  QueryOptions query;
  query.t_max = length * (1 - 1e-9);
  return scene.Occluded(Ray{eye, to / length}, query);
}

// Moves every vertex seen through glass only back along its ray until the
// eye no longer sees it past the optics; returns how many moved.
int KeepInShadow(const OpticsScene& scene, const Eigen::Vector3d& eye, const VertexPaths& paths, double base, double mu,
                 double d_min, mesh::Vertices& V) {
  std::atomic<int> moved{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, static_cast<int>(V.rows()), 256), [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      if (paths.status[v] != VertexStatus::kMapped || paths.reflections[v] != 0) continue;
      const Eigen::Vector3d o = paths.last_origin.row(v), d = paths.last_direction.row(v);
      const double s = base + mu * (paths.distance[v] - d_min);
      if (Shadowed(scene, eye, o + s * d)) continue;
      // The exit point itself is behind the glass: bisect for where the ray leaves the shadow.
      double inside = 0, outside = s;
      if (!Shadowed(scene, eye, o + 1e-6 * s * d)) continue;
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (inside + outside);
        (Shadowed(scene, eye, o + mid * d) ? inside : outside) = mid;
      }
      V.row(v) = (o + 0.95 * inside * d).transpose();
      ++moved;
    }
  });
  return moved;
}

bool Placed(const VertexPaths& paths, int v) {
  return paths.status[v] == VertexStatus::kMapped || paths.status[v] == VertexStatus::kMaxBounces;
}

// The vertex counts per status and the range of path lengths placed.
void CountVertices(const VertexPaths& paths, int n, DeformResult& result) {
  double d_min = std::numeric_limits<double>::infinity(), d_max = 0;
  for (int v = 0; v < n; ++v) {
    switch (paths.status[v]) {
      case VertexStatus::kMapped: ++result.mapped; break;
      case VertexStatus::kMaxBounces: ++result.mapped; ++result.max_bounces_hit; break;
      case VertexStatus::kDirect: ++result.unmapped; break;
      case VertexStatus::kFailed: ++result.unmapped; ++result.failed; break;
    }
    result.tir += paths.tir[v];
    if (Placed(paths, v)) {
      d_min = std::min(d_min, paths.distance[v]);
      d_max = std::max(d_max, paths.distance[v]);
    }
  }
  result.d_min = result.mapped > 0 ? d_min : 0;
  result.d_max = d_max;
}

// Stretch of every face mapped through the optics (0 for the others), and the
// median stretch of the faces that took each path (each optic magnifies
// differently).
void FaceStretches(const mesh::TriMesh& target, const VertexPaths& paths, const mesh::Vertices& deformed,
                   std::vector<double>& stretch, std::unordered_map<std::uint64_t, double>& median) {
  stretch.assign(target.NumFaces(), 0.0);
  std::unordered_map<std::uint64_t, std::vector<double>> by_path;
  // Per face in parallel (each writes its own entry), then grouped in face order.
  auto mapped_alike = [&](int f) {
    const int i = target.F(f, 0), j = target.F(f, 1), k = target.F(f, 2);
    return paths.status[i] == VertexStatus::kMapped && paths.status[j] == VertexStatus::kMapped &&
           paths.status[k] == VertexStatus::kMapped && paths.signature[i] == paths.signature[j] &&
           paths.signature[j] == paths.signature[k];
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, target.NumFaces(), 4096), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f != range.end(); ++f) {
      if (!mapped_alike(f)) continue;
      const int i = target.F(f, 0), j = target.F(f, 1), k = target.F(f, 2);
      stretch[f] = FaceStretch(target.V.row(i), target.V.row(j), target.V.row(k), deformed.row(i), deformed.row(j),
                               deformed.row(k));
    }
  });
  // Neighbouring faces mostly share a path: look its group up once per run of them.
  std::vector<double>* group = nullptr;
  std::uint64_t group_signature = 0;
  for (int f = 0; f < target.NumFaces(); ++f) {
    if (!mapped_alike(f)) continue;
    const std::uint64_t signature = paths.signature[target.F(f, 0)];
    if (group == nullptr || signature != group_signature) {
      group = &by_path[signature];  // references into an unordered_map stay valid
      group_signature = signature;
    }
    group->push_back(stretch[f]);
  }
  for (auto& [signature, values] : by_path) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    median[signature] = values[values.size() / 2];
  }
}

// The faces of the deformed mesh: torn, overstretched and (by the policy)
// unmapped faces are left out; an odd number of reflections mirrors the
// image, so those faces are flipped to keep the surface outward (decided per
// face by its vertices' majority). Each face's fate is decided in parallel
// (each writes its own entry), then the kept ones are gathered in face order.
enum class FaceFate : std::uint8_t { kKept, kFlipped, kTorn, kStretched, kDropped };

template <typename MedianOf>
FaceFate DecideFace(const Eigen::Vector3i& face, const VertexPaths& paths, const DeformOptions& options, double stretch,
                    MedianOf&& median_of) {
  int odd = 0, unplaced = 0;
  for (int k = 0; k < 3; ++k) {
    odd += Placed(paths, face[k]) && (paths.reflections[face[k]] % 2 == 1);
    unplaced += !Placed(paths, face[k]);
  }
  // A face whose corners took different paths (one through a lens, one
  // past it) would be stretched across the gap between the two images:
  // the surface tears there.
  const bool torn = (unplaced != 0 && unplaced != 3) || paths.signature[face[0]] != paths.signature[face[1]] ||
                    paths.signature[face[1]] != paths.signature[face[2]];
  if (torn) return FaceFate::kTorn;
  if (stretch > 0 && stretch > options.max_stretch * median_of(paths.signature[face[0]])) return FaceFate::kStretched;
  if (options.unmapped == UnmappedPolicy::kDrop && unplaced > 0) return FaceFate::kDropped;
  return odd >= 2 ? FaceFate::kFlipped : FaceFate::kKept;
}

void KeepFaces(const mesh::TriMesh& target, const VertexPaths& paths, const DeformOptions& options,
               const std::vector<double>& stretch, const std::unordered_map<std::uint64_t, double>& median,
               DeformResult& result) {
  const int n = target.NumFaces();
  std::vector<FaceFate> fate(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 4096), [&](const tbb::blocked_range<int>& range) {
    // Neighbouring faces mostly share a path: look its median up once per run of them.
    std::uint64_t run_signature = 0;
    double run_median = 0;
    bool run_known = false;
    const auto median_of = [&](std::uint64_t signature) {
      if (!run_known || signature != run_signature) {
        const auto it = median.find(signature);
        run_median = it == median.end() ? 0.0 : it->second;
        run_signature = signature;
        run_known = true;
      }
      return run_median;
    };
    for (int f = range.begin(); f != range.end(); ++f)
      fate[f] = DecideFace(target.F.row(f).transpose(), paths, options, stretch[f], median_of);
  });
  result.mesh.F.resize(n, 3);
  int kept = 0;
  for (int f = 0; f < n; ++f) {
    switch (fate[f]) {
      case FaceFate::kTorn: ++result.torn_faces; continue;
      case FaceFate::kStretched: ++result.stretched_faces; continue;
      case FaceFate::kDropped: ++result.dropped_faces; continue;
      case FaceFate::kKept: result.mesh.F.row(kept++) = target.F.row(f); continue;
      case FaceFate::kFlipped:
        result.mesh.F.row(kept++) << target.F(f, 0), target.F(f, 2), target.F(f, 1);
        ++result.flipped_faces;
        continue;
    }
  }
  result.mesh.F.conservativeResize(kept, 3);
}

// The vertices both eyes' rays meet for, moved there (or the blend's share of
// the way from their delta/mu position).
void PlaceForStereo(const StereoPlacement& stereo, double blend, DeformResult& result) {
  result.unrealisable_vertex = stereo.unserved;
  result.stereo_placed = MoveWhereRaysMeet(stereo, blend, result.mesh.V);
  result.stereo_unrealisable = stereo.unrealisable;
}

// Whether the target encloses a positive volume and the deformed mesh (the
// same faces) a negative one. The two sums are independent: on two cores
// they run at once.
bool TurnedInward(const mesh::TriMesh& target, const mesh::TriMesh& deformed) {
  double before = 0, after = 0;
  tbb::parallel_invoke([&] { before = mesh::SignedVolume(target.V, target.F); },
                       [&] { after = mesh::SignedVolume(deformed.V, deformed.F); });
  return before > 0 && after < 0;
}

}  // namespace

DeformResult PlaceDeformedVertices(const mesh::TriMesh& target, const VertexPaths& paths, const DeformOptions& options,
                                   const OpticsScene* scene, const Eigen::Vector3d& eye, const StereoPlacement* stereo) {
  options.Check();
  if (options.placement == VertexPlacement::kStereo && stereo == nullptr)
    throw std::logic_error("PlaceDeformedVertices: placement = stereo needs the stereo placement (PlaceForBothEyes)");
  DeformResult result;
  const int n = target.NumVertices();
  result.total = n;
  result.diagonal = mesh::BoundingBox(target.V).diagonal().norm();
  CountVertices(paths, n, result);
  const double base = options.delta ? *options.delta * result.diagonal : result.d_min;
  result.mesh.V = target.V;  // normals of the target would be wrong for the deformed shape
  result.mesh.C = target.C;
  for (int v = 0; v < n; ++v) {
    if (!Placed(paths, v)) continue;
    const double s = base + options.mu * (paths.distance[v] - result.d_min);
    result.mesh.V.row(v) = paths.last_origin.row(v) + s * paths.last_direction.row(v);
  }
  if (options.keep_in_shadow && scene != nullptr) {
    result.shadowed_vertices = KeepInShadow(*scene, eye, paths, base, options.mu, result.d_min, result.mesh.V);
  }
  if (options.placement == VertexPlacement::kStereo) PlaceForStereo(*stereo, options.stereo_blend, result);
  std::vector<double> stretch(target.NumFaces(), 0.0);
  std::unordered_map<std::uint64_t, double> median;
  if (options.max_stretch > 0) FaceStretches(target, paths, result.mesh.V, stretch, median);
  KeepFaces(target, paths, options, stretch, median, result);
  // Refraction through a focus mirrors the image too (the water jar): when
  // the deformed surface is still whole, it is turned outward as a whole.
  const int kept = result.mesh.NumFaces();
  if (kept == target.NumFaces() && TurnedInward(target, result.mesh)) {
    result.mesh.F.col(1).swap(result.mesh.F.col(2));
    result.flipped_faces = kept - result.flipped_faces;
  }
  result.caps.first_cap_face = result.mesh.NumFaces();
  if (options.cap_torn && kept < target.NumFaces() && mesh::AnalyseEdges(target.F, n).Closed()) {
    std::vector<Eigen::Vector3d> optic_centres;
    if (scene != nullptr)
      for (const OpticalElement& e : scene->elements()) optic_centres.push_back(mesh::BoundingBox(e.mesh.V).center());
    result.caps = CapTornBorders(target, paths, eye, optic_centres, result.mesh);
  }
  return result;
}

}  // namespace anamorph::optics
