#include "anamorph/optics/stereo_placement.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"

namespace anamorph::optics {
namespace {

bool LeftTheOptics(const VertexPaths& paths, int v) { return paths.status[v] == VertexStatus::kMapped; }

}  // namespace

std::pair<Eigen::Vector3d, Eigen::Vector3d> EyePair(const CameraSpec& viewer, double ipd_mm) {
  const Eigen::Vector3d forward = (viewer.look_at - viewer.eye).normalized();
  const Eigen::Vector3d right = forward.cross(viewer.up).normalized();
  if (!right.allFinite()) throw Error("viewer.up is parallel to the view direction: the eyes' horizontal is undefined");
  return {viewer.eye - 0.5 * ipd_mm * right, viewer.eye + 0.5 * ipd_mm * right};
}

StereoPlacement MeetRays(const VertexPaths& design, const VertexPaths& left, const VertexPaths& right) {
  const int n = static_cast<int>(design.status.size());
  StereoPlacement s;
  s.position.setZero(n, 3);
  s.realisable.assign(n, 0);
  s.unserved.assign(n, 0);
  s.residual_mm.assign(n, 0.0);
  s.meet_mm.assign(n, 0.0);
  std::vector<double> residuals;
  for (int v = 0; v < n; ++v) {
    if (!LeftTheOptics(design, v)) continue;
    const bool alike = LeftTheOptics(left, v) && LeftTheOptics(right, v) && left.signature[v] == design.signature[v] &&
                       right.signature[v] == design.signature[v];
    // Closest approach of o1 + a d1 and o2 + b d2 (unit directions).
    const Eigen::Vector3d o1 = left.last_origin.row(v), d1 = left.last_direction.row(v);
    const Eigen::Vector3d o2 = right.last_origin.row(v), d2 = right.last_direction.row(v);
    const Eigen::Vector3d w = o1 - o2;
    const double c = d1.dot(d2), p = d1.dot(w), q = d2.dot(w), det = 1 - c * c;
    // Parallel rays meet at no finite point; 1e-12 is about 0.2 arcsec apart.
    const double a = det > 1e-12 ? (c * q - p) / det : -1, b = det > 1e-12 ? (q - c * p) / det : -1;
    if (!alike || !(a > 0 && b > 0)) {
      ++s.unrealisable;
      s.unserved[v] = 1;
      continue;
    }
    const Eigen::Vector3d x1 = o1 + a * d1, x2 = o2 + b * d2;
    s.position.row(v) = (0.5 * (x1 + x2)).transpose();
    s.realisable[v] = 1;
    s.residual_mm[v] = (x1 - x2).norm();
    s.meet_mm[v] = 0.5 * (a + b);
    residuals.push_back(s.residual_mm[v]);
    ++s.realisable_count;
  }
  if (!residuals.empty()) {
    s.residual_median_mm = Median(residuals);
    s.residual_max_mm = *std::max_element(residuals.begin(), residuals.end());
  }
  return s;
}

StereoPlacement PlaceForBothEyes(const OpticsScene& scene, const CameraSpec& viewer, double ipd_mm, const mesh::TriMesh& target,
                                 const VertexPaths& design, const TraceOptions& options) {
  const auto [left_eye, right_eye] = EyePair(viewer, ipd_mm);
  StereoPlacement s =
      MeetRays(design, TraceVertexPaths(scene, left_eye, target, options), TraceVertexPaths(scene, right_eye, target, options));
  s.left_eye = left_eye;
  s.right_eye = right_eye;
  // The path before the last ray, unfolded: eye to the first hit (on the
  // straight eye-to-target line), then on to the last interaction.
  s.disparity_arcmin.assign(target.NumVertices(), 0.0);
  std::vector<double> disparities;
  for (int v = 0; v < target.NumVertices(); ++v) {
    if (!s.realisable[v]) continue;
    const Eigen::Vector3d to = target.V.row(v).transpose() - viewer.eye;
    const Eigen::Vector3d first_hit = viewer.eye + (to.norm() - design.distance[v]) * to.normalized();
    const double path = (first_hit - viewer.eye).norm() +
                        (design.last_origin.row(v).transpose() - first_hit).norm() + s.meet_mm[v];
    s.disparity_arcmin[v] = path > 0 ? s.residual_mm[v] / path * (180 * 60 / M_PI) : 0.0;
    disparities.push_back(s.disparity_arcmin[v]);
  }
  if (!disparities.empty()) {
    s.disparity_median_arcmin = Median(disparities);
    s.disparity_max_arcmin = *std::max_element(disparities.begin(), disparities.end());
  }
  return s;
}

int MoveWhereRaysMeet(const StereoPlacement& stereo, double blend, mesh::Vertices& V) {
  int moved = 0;
  for (int v = 0; v < V.rows(); ++v) {
    if (!stereo.realisable[v]) continue;
    V.row(v) = (1 - blend) * V.row(v) + blend * stereo.position.row(v);
    ++moved;
  }
  return moved;
}

Eigen::AlignedBox3d StereoPlacedBox(const StereoPlacement& stereo, const mesh::Vertices& placed) {
  if (placed.rows() != static_cast<Eigen::Index>(stereo.realisable.size()))
    throw std::logic_error("StereoPlacedBox: " + std::to_string(placed.rows()) + " vertices, the stereo placement has " +
                           std::to_string(stereo.realisable.size()));
  mesh::Vertices V = placed;
  MoveWhereRaysMeet(stereo, 1, V);
  return mesh::BoundingBox(V);
}

}  // namespace anamorph::optics
