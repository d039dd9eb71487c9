// Refusals of the photo path: the sparse photo cloud can hold too little of
// the bench or ring for the segmentation to tell them from the mirror, and a
// wrong mirror must stop the command rather than be written. The markers on
// the clamp ring are independent evidence of where the ring is.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/photos.h"

namespace anamorph::scan {
namespace {

constexpr double kMaxSlopeDeg = 60;
// The rim found against the die: a pressed dome's rim is the die circle, so
// 3 % (15 mm on a 500 mm die) is already a fixture or segmentation error.
constexpr double kDieTolerance = 0.03;
// Marker centres off the clamp plane: printed markers lie on the ring top.
constexpr double kMarkerPlaneMinMm = 2;

// Circle through the marker centres in their plane: centre, radius and the
// plane's normal; false with fewer than three markers or markers on a line.
bool MarkerCircle(const std::vector<PhotoMarker>& markers, Eigen::Vector3d* centre, double* radius) {
  std::vector<Eigen::Vector3d> p;
  for (const PhotoMarker& m : markers)
    if (m.used) p.push_back(m.centre_mm);
  if (p.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : p) mean += q / static_cast<double>(p.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& q : p) C += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (!(es.eigenvalues()[1] > 1e-6 * es.eigenvalues()[2])) return false;
  const Eigen::Vector3d u = es.eigenvectors().col(2), v = es.eigenvectors().col(1);
  // Algebraic circle fit x^2 + y^2 + a x + b y + c = 0 in the plane.
  Eigen::MatrixXd A(p.size(), 3);
  Eigen::VectorXd rhs(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double x = (p[k] - mean).dot(u), y = (p[k] - mean).dot(v);
    A.row(static_cast<Eigen::Index>(k)) << x, y, 1;
    rhs[static_cast<Eigen::Index>(k)] = -(x * x + y * y);
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(rhs);
  const double cx = -s[0] / 2, cy = -s[1] / 2, r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0)) return false;
  *centre = mean + cx * u + cy * v;
  *radius = std::sqrt(r2);
  return true;
}

const char* const kMoreEvidence =
    "photograph the clamp ring and the bench all round (every photo showing the ring and some bench), give the "
    "mirror and the bench more texture (speckle), or crop to the mirror (--crop-radius with --crop-center)";

}  // namespace

void CheckPhotoScan(const PhotoResult& p, const ScanResult& r, const ScanOptions& o) {
  const Segmentation& seg = r.segmentation;
  const FitSummary& f = r.fit;
  const std::string fitted = "the fitted mirror (aperture " + Millimetres(f.aperture_diameter_mm) + ", R " + Millimetres(f.sphere_radius_mm) + ")";
  const bool aruco = p.scale_source == "aruco";
  // Where the ring top is: the clamp plane the mirror's rim meets, or, with no
  // rim in the sparse cloud, the ring the fixture found above its bench (the
  // largest plane) when the die circle was placed about it. Without either
  // the mirror is only "the largest curved part", and a bench or ring top
  // sampled sparsely is one.
  Eigen::Vector3d ring_normal = Eigen::Vector3d::UnitZ();
  double ring_offset = 0, limit = std::max(kMarkerPlaneMinMm, 3 * seg.plane_band_mm);
  std::string ring_name;
  const bool rim = seg.has_rim && seg.clamp_plane >= 0;
  if (rim) {
    const ScenePlane& clamp = seg.planes[static_cast<std::size_t>(seg.clamp_plane)];
    ring_normal = clamp.normal, ring_offset = clamp.offset, ring_name = "the plane taken for the clamp ring";
    // A bench with fewer points than another plane: which plane is which is
    // then a guess (the ring top of a sparse bench was taken for the bench). A
    // level split into parts (a sparse annulus) counts as one, and the clamp
    // plane is known from the mirror's contact, not from its size.
    const auto level = [&](const ScenePlane& q, const ScenePlane& ref) {
      return std::abs(q.normal.dot(ref.normal)) > 0.99 &&
             std::abs(q.offset * (q.normal.dot(ref.normal) > 0 ? 1 : -1) - ref.offset) < 3 * seg.plane_band_mm;
    };
    const auto points_at = [&](const ScenePlane& ref) {
      long long n = 0;
      for (const ScenePlane& q : seg.planes) n += level(q, ref) ? q.points : 0;
      return n;
    };
    for (const ScenePlane& bench : seg.planes) {
      if (bench.role != "bench") continue;
      const long long on_bench = points_at(bench);
      for (const ScenePlane& q : seg.planes)
        if (!level(q, bench) && !level(q, clamp) && points_at(q) > on_bench)
          throw Error("photos: the plane taken for the bench holds " + std::to_string(on_bench) +
                      " points, fewer than another plane (" + std::to_string(points_at(q)) +
                      "), so the bench is not clearly found: " + kMoreEvidence);
    }
  } else if (r.die_circle_about_fixture && r.fixture.has_bench && r.fixture.has_ring && aruco) {
    // Fixture frame: bench at z = 0, ring top at z = ring_height_mm.
    const Eigen::Isometry3d& F = r.fixture.fixture_from_scan;
    ring_normal = F.linear().row(2).transpose(), ring_offset = F.translation().z() - r.fixture.ring_height_mm;
    limit = std::min(limit, 0.5 * r.fixture.ring_height_mm);
    ring_name = "the ring top found " + Millimetres(r.fixture.ring_height_mm) + " above the bench (the largest plane)";
  } else {
    throw Error("photos: no clamp ring found in the photo cloud (" + std::to_string(seg.planes.size()) + " planes, " +
                (seg.clamp_plane < 0 ? "none touched by the mirror" : "the mirror's rim not found") +
                (r.die_circle_about_fixture ? std::string(", and no ring above the bench") : std::string()) +
                "), so the mirror cannot be told from the bench or the ring: " + kMoreEvidence);
  }
  // The markers lie on the ring top: the plane taken for it must pass through them.
  if (aruco) {
    std::vector<double> off;
    for (const PhotoMarker& m : p.marker_list)
      if (m.used) off.push_back(std::abs(ring_normal.dot(m.centre_mm) + ring_offset));
    if (!off.empty()) {
      const double median = Median(off);
      if (median > limit)
        throw Error("photos: the markers lie " + Millimetres(median) + " (median) off " + ring_name + " (more than " + Millimetres(limit) +
                    "): the bench or another level was probably taken for the ring. Put the markers flat on the clamp "
                    "ring top, or " + kMoreEvidence);
    }
  }
  Eigen::Vector3d centre;
  double radius = 0;
  const bool circle = aruco && MarkerCircle(p.marker_list, &centre, &radius);
  if (rim && o.die_diameter_mm > 0 && std::abs(2 * seg.rim_radius_mm / o.die_diameter_mm - 1) > kDieTolerance)
    throw Error("photos: the mirror's rim found in the photos is " + Millimetres(2 * seg.rim_radius_mm) + " across, more than " +
                Str(100 * kDieTolerance) + " % from the die diameter " + Millimetres(o.die_diameter_mm) + " (scale " +
                p.scale_source + (p.scale_source == "aruco" ? ", " + std::to_string(p.markers) + " markers" : "") +
                "): the wrong surface was found or the scale is wrong; check --die-diameter and --marker-size, or " +
                kMoreEvidence);
  if (circle) {
    const Eigen::Vector3d aperture_centre = r.model.world_from_mirror * Eigen::Vector3d(r.model.xc, r.model.yc, 0);
    const Eigen::Vector3d axis = r.model.world_from_mirror.linear().col(2);
    const Eigen::Vector3d d = aperture_centre - centre;
    const double lateral = (d - axis * axis.dot(d)).norm();
    if (f.aperture_diameter_mm > 2 * radius || lateral > 0.25 * radius)
      throw Error("photos: " + fitted + " does not lie inside the markers on the clamp ring (circle of " +
                  Millimetres(2 * radius) + ", aperture centre " + Millimetres(lateral) + " off its axis): the bench or the ring was "
                  "probably taken for the mirror; " + kMoreEvidence);
  }
  if (f.max_slope_deg > kMaxSlopeDeg)
    throw Error("photos: " + fitted + " has slopes up to " + Str(std::round(f.max_slope_deg)) + " deg, above " +
                Str(kMaxSlopeDeg) + " deg, which a pressed mirror does not have: the fit is not of the mirror; give "
                "--die-diameter, or crop to the mirror (--crop-radius, --crop-center)");
}

}  // namespace anamorph::scan
