#pragma once
// The fixture seen in a scan: the bench plane and the press clamp ring. It
// breaks the mirror's symmetry, so registration and cropping rely on it.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "anamorph/scan/clean.h"
#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct FixtureOptions {
  double plane_threshold_mm = 1.0;  // RANSAC inlier distance of the bench plane
  double min_bench_fraction = 0.1;  // smaller planes are not taken for the bench
  double ring_band_mm = 0.8;        // half thickness of the ring-top band
  int min_ring_points = 300;
  double min_ring_height_mm = 3;    // the ring top is at least this far above the bench
  void Check() const;
};

struct Fixture {
  bool has_bench = false;
  bool has_ring = false;
  Plane bench;                      // in the scan frame, normal pointing up (to the fixture)
  // Bench at z = 0, +Z up, origin below the ring centre (or the centroid of
  // what stands on the bench when there is no ring).
  Eigen::Isometry3d fixture_from_scan = Eigen::Isometry3d::Identity();
  double ring_height_mm = 0;        // ring top above the bench
  double ring_inner_radius_mm = 0;  // opening of the ring (the mirror's aperture)
  double ring_outer_radius_mm = 0;
  std::string note;                 // what was not found
};

Fixture FindFixture(const PointCloud& cloud, const FixtureOptions& options = {});

}  // namespace anamorph::scan
