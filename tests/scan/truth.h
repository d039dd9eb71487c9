#pragma once
// Ground-truth comparisons for the scan tests (synthetic scanner).
#include <cmath>
#include <functional>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/scan/simulate.h"

namespace anamorph::scan::testing {

struct SurfaceError {
  double height_rms_mm = 0;
  double normal_mean_deg = 0;
  double normal_max_deg = 0;
  int samples = 0;
};

// Errors of mesh vertices/normals (first scan's frame) against the truth, over
// vertices whose fixture-frame (x, y) is `inside`.
inline SurfaceError CompareToTruth(const SimulatedScans& sim, const mesh::Vertices& V, const mesh::Vertices& N,
                                   const std::function<bool(double, double)>& inside) {
  const Eigen::Isometry3d fixture_from_first = sim.scan_from_fixture[0].inverse();
  SurfaceError e;
  double sse = 0, sum = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d q = fixture_from_first * Eigen::Vector3d(V.row(i).transpose());
    if (!inside(q.x(), q.y())) continue;
    const double dh = q.z() - sim.MirrorHeight(q.x(), q.y());
    Eigen::Vector3d n = fixture_from_first.linear() * N.row(i).transpose();
    const double c = std::clamp(n.normalized().dot(sim.MirrorNormal(q.x(), q.y())), -1.0, 1.0);
    const double angle = std::acos(c) * 180 / M_PI;
    sse += dh * dh;
    sum += angle;
    e.normal_max_deg = std::max(e.normal_max_deg, angle);
    ++e.samples;
  }
  if (e.samples) e.height_rms_mm = std::sqrt(sse / e.samples), e.normal_mean_deg = sum / e.samples;
  return e;
}

// ... over vertices within `radius` of the ring axis.
inline SurfaceError CompareToTruth(const SimulatedScans& sim, const mesh::Vertices& V, const mesh::Vertices& N,
                                   double radius) {
  return CompareToTruth(sim, V, N, [&](double x, double y) { return std::hypot(x, y) <= radius; });
}

// ... over vertices at least `inset` inside the mirror's outline.
inline SurfaceError CompareToTruthInset(const SimulatedScans& sim, const mesh::Vertices& V, const mesh::Vertices& N,
                                        double inset) {
  return CompareToTruth(sim, V, N, [&](double x, double y) {
    for (const auto& [dx, dy] : std::vector<std::pair<double, double>>{{0, 0}, {inset, 0}, {-inset, 0}, {0, inset}, {0, -inset}})
      if (!sim.OnMirror(x + dx, y + dy)) return false;
    return true;
  });
}

// RMS misalignment of scan k's mirror points between the estimated and the
// true pose in the first scan's frame: the full displacement, or (normal_only)
// its component along the true surface normal, i.e. how far the registered
// surface lies off the true one.
inline double MisalignmentRms(const SimulatedScans& sim, int k, const Eigen::Isometry3d& first_from_scan,
                              bool normal_only = false) {
  const Eigen::Isometry3d fixture_from_first = sim.scan_from_fixture[0].inverse();
  const Eigen::Isometry3d truth = sim.FirstFromScan(k);
  const Eigen::Isometry3d fixture_from_scan = sim.scan_from_fixture[k].inverse();
  const double ra = sim.options.aperture_mm / 2;
  double sse = 0;
  int n = 0;
  const auto& P = sim.scans[k].P;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    const Eigen::Vector3d q = fixture_from_scan * p;
    if (std::hypot(q.x(), q.y()) > ra) continue;
    const Eigen::Vector3d d = fixture_from_first.linear() * (first_from_scan * p - truth * p);
    sse += normal_only ? std::pow(d.dot(sim.MirrorNormal(q.x(), q.y())), 2) : d.squaredNorm();
    ++n;
  }
  return n ? std::sqrt(sse / n) : 0.0;
}

}  // namespace anamorph::scan::testing
