// Bench plane by RANSAC, clamp-ring top as the densest height band above it,
// ring centre by a geometric circle fit (Gauss-Newton) of that band.
#include "anamorph/scan/fixture.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"
#include "circle_fit.h"

namespace anamorph::scan {

void FixtureOptions::Check() const {
  if (!(plane_threshold_mm > 0)) throw Error("fixture.plane_threshold_mm = " + std::to_string(plane_threshold_mm) + ": must be > 0");
  if (!(min_bench_fraction > 0 && min_bench_fraction < 1))
    throw Error("fixture.min_bench_fraction = " + std::to_string(min_bench_fraction) + ": must be in (0, 1)");
  if (!(ring_band_mm > 0)) throw Error("fixture.ring_band_mm = " + std::to_string(ring_band_mm) + ": must be > 0");
}

Fixture FindFixture(const PointCloud& cloud, const FixtureOptions& o) {
  o.Check();
  Fixture fx;
  Plane plane;
  if (!FindDominantPlane(cloud, o.plane_threshold_mm, &plane) ||
      plane.inliers.size() < o.min_bench_fraction * cloud.size()) {
    fx.note = "no bench plane (largest plane holds < " + std::to_string(o.min_bench_fraction * 100) + " % of the points)";
    return fx;
  }
  // Up is the side holding most of the off-plane points.
  int above = 0, below = 0;
  for (int i = 0; i < cloud.size(); ++i) {
    const double d = plane.Distance(cloud.P.row(i).transpose());
    if (d > 3 * o.plane_threshold_mm) ++above;
    if (d < -3 * o.plane_threshold_mm) ++below;
  }
  if (below > above) plane.normal = -plane.normal, plane.offset = -plane.offset;
  fx.has_bench = true;
  fx.bench = plane;
  // Fixture frame axes: Z = bench normal, X = scan X projected.
  const Eigen::Vector3d ez = plane.normal;
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - ez.x() * ez;
  if (ex.norm() < 0.1) ex = Eigen::Vector3d::UnitY() - ez.y() * ez;
  ex.normalize();
  const Eigen::Vector3d ey = ez.cross(ex);
  Eigen::Matrix3d R;
  R.row(0) = ex.transpose(), R.row(1) = ey.transpose(), R.row(2) = ez.transpose();
  // Local coordinates: (u, v) in the plane, z above it.
  std::vector<Eigen::Vector3d> up;
  up.reserve(cloud.size());
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.P.row(i).transpose();
    const double z = plane.Distance(p);
    if (z > o.min_ring_height_mm) up.emplace_back(ex.dot(p), ey.dot(p), z);
  }
  auto set_frame = [&](double cu, double cv) {
    fx.fixture_from_scan.linear() = R;
    fx.fixture_from_scan.translation() = Eigen::Vector3d(-cu, -cv, plane.offset);
  };
  if (up.empty()) {
    set_frame(0, 0);
    fx.note = "nothing stands on the bench";
    return fx;
  }
  double cu = 0, cv = 0;
  for (const auto& p : up) cu += p.x(), cv += p.y();
  cu /= up.size(), cv /= up.size();
  set_frame(cu, cv);
  // Ring top: the densest 0.5 mm height bin.
  double zmax = 0;
  for (const auto& p : up) zmax = std::max(zmax, p.z());
  const double bin = 0.5;
  std::vector<int> hist(static_cast<std::size_t>(zmax / bin) + 2, 0);
  for (const auto& p : up) ++hist[static_cast<std::size_t>(p.z() / bin)];
  const std::size_t peak = std::max_element(hist.begin(), hist.end()) - hist.begin();
  std::vector<double> zs;
  for (const auto& p : up)
    if (std::abs(p.z() - (peak + 0.5) * bin) < 2 * o.ring_band_mm) zs.push_back(p.z());
  std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
  const double H = zs[zs.size() / 2];
  std::vector<Eigen::Vector2d> band;
  for (const auto& p : up)
    if (std::abs(p.z() - H) < o.ring_band_mm) band.emplace_back(p.x(), p.y());
  if (static_cast<int>(band.size()) < o.min_ring_points) {
    fx.note = "no clamp ring (ring-top band holds only " + std::to_string(band.size()) + " points)";
    return fx;
  }
  // Circle through the band, started at the centroid of what stands on the bench.
  Eigen::Vector2d centre(cu, cv);
  double radius = 0;
  internal::FitCircle(band, &centre, &radius);
  const Eigen::Vector3d c(centre.x(), centre.y(), radius);
  std::vector<double> radii;
  for (const auto& p : band) radii.push_back((p - c.head<2>()).norm());
  std::sort(radii.begin(), radii.end());
  fx.has_ring = true;
  fx.ring_height_mm = H;
  fx.ring_inner_radius_mm = radii[static_cast<std::size_t>(0.01 * (radii.size() - 1))];
  fx.ring_outer_radius_mm = radii[static_cast<std::size_t>(0.99 * (radii.size() - 1))];
  set_frame(c.x(), c.y());
  return fx;
}

}  // namespace anamorph::scan
