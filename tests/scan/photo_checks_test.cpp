// CheckPhotoScan on results made by hand: each refusal alone, and the
// result it is a variation of passing.
#include <gtest/gtest.h>

#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::scan {
namespace {

struct Case {
  PhotoResult photos;
  ScanResult scan;
  ScanOptions options;
};

// A 1000 mm dome (R 1101.67 mm) whose rim lies on the clamp plane z = 0, the
// bench 40 mm below, 8 markers on the ring at 560 mm.
Case GoodCase() {
  Case c;
  c.photos.scale_source = "aruco";
  c.photos.markers = 8;
  for (int k = 0; k < 8; ++k) {
    PhotoMarker m;
    m.id = k;
    m.used = true;
    m.centre_mm = Eigen::Vector3d(560 * std::cos(k * M_PI / 4), 560 * std::sin(k * M_PI / 4), 0.1);
    c.photos.marker_list.push_back(m);
  }
  Segmentation& s = c.scan.segmentation;
  s.has_rim = true;
  s.rim_radius_mm = 499;
  s.plane_band_mm = 0.4;
  s.clamp_plane = 0;
  ScenePlane clamp, bench;
  clamp.normal = Eigen::Vector3d::UnitZ(), clamp.offset = 0, clamp.points = 9000, clamp.role = "clamp";
  bench.normal = Eigen::Vector3d::UnitZ(), bench.offset = 40, bench.points = 4000, bench.role = "bench";
  s.planes = {clamp, bench};
  c.scan.fit.aperture_diameter_mm = 994;
  c.scan.fit.sphere_radius_mm = 1101.5;
  c.scan.fit.max_slope_deg = 27;
  c.options.die_diameter_mm = 1000;
  return c;
}

std::string Refusal(const Case& c) {
  try {
    CheckPhotoScan(c.photos, c.scan, c.options);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PhotoChecks, GoodScanPasses) {
  EXPECT_EQ(Refusal(GoodCase()), "");
  Case c = GoodCase();
  c.options.die_diameter_mm = 0;  // no die known: nothing to check it against
  c.scan.segmentation.rim_radius_mm = 400;
  c.scan.fit.aperture_diameter_mm = 794;
  EXPECT_EQ(Refusal(c), "");
}

TEST(PhotoChecks, NoRingIsRefused) {
  Case c = GoodCase();
  c.scan.segmentation.has_rim = false;
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("no clamp ring found"), std::string::npos) << m;
  EXPECT_NE(m.find("photograph the clamp ring"), std::string::npos) << m;
  c = GoodCase();
  c.scan.segmentation.clamp_plane = -1;
  EXPECT_NE(Refusal(c).find("none touched by the mirror"), std::string::npos) << Refusal(c);
}

TEST(PhotoChecks, WithoutARimTheFixturesRingMustCarryTheMarkers) {
  Case c = GoodCase();
  c.scan.segmentation.has_rim = false;
  c.scan.die_circle_about_fixture = true;
  c.scan.fixture.has_bench = c.scan.fixture.has_ring = true;
  c.scan.fixture.ring_height_mm = 40;
  c.scan.fixture.fixture_from_scan = Eigen::Translation3d(0, 0, 40) * Eigen::Isometry3d::Identity();  // bench at z = -40
  EXPECT_EQ(Refusal(c), "");
  // The sparse bench: the ring top (z = 0) taken for the bench, a
  // "ring" found 12 mm above it; the markers lie on the "bench".
  c.scan.fixture.fixture_from_scan = Eigen::Isometry3d::Identity();
  c.scan.fixture.ring_height_mm = 12;
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("the markers lie 11.9 mm (median) off the ring top found 12 mm above the bench"), std::string::npos) << m;
  c.scan.fixture.has_ring = false;
  EXPECT_NE(Refusal(c).find("no clamp ring found"), std::string::npos) << Refusal(c);
}

TEST(PhotoChecks, BenchWithFewerPointsThanAnotherPlaneIsRefused) {
  Case c = GoodCase();
  ScenePlane step;
  step.normal = Eigen::Vector3d::UnitZ(), step.offset = 20, step.points = 4500, step.role = "plane";
  c.scan.segmentation.planes.push_back(step);
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("bench holds 4000 points, fewer than another plane (4500)"), std::string::npos) << m;
  c.scan.segmentation.planes.back().points = 3500;  // a smaller step below the ring is no doubt
  EXPECT_EQ(Refusal(c), "");
}

TEST(PhotoChecks, MarkersOffTheClampPlaneAreRefused) {
  Case c = GoodCase();
  // The bench taken for the clamp plane: the markers stand 40 mm above it.
  c.scan.segmentation.planes[0].offset = 40;
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("the markers lie 40.1 mm (median) off the plane taken for the clamp ring"), std::string::npos) << m;
}

TEST(PhotoChecks, RimFarFromTheDieIsRefused) {
  Case c = GoodCase();
  c.scan.segmentation.rim_radius_mm = 470;  // 940 mm across on a 1000 mm die: 6 %
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("940 mm across, more than 3 % from the die diameter 1000 mm"), std::string::npos) << m;
  c.scan.segmentation.rim_radius_mm = 490;  // 2 %: accepted
  EXPECT_EQ(Refusal(c), "");
}

TEST(PhotoChecks, MirrorReachingPastTheMarkersIsRefused) {
  Case c = GoodCase();
  c.options.die_diameter_mm = 0;
  c.scan.fit.aperture_diameter_mm = 1725;  // the bench fitted as the mirror (issue 20)
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("does not lie inside the markers on the clamp ring (circle of 1120 mm"), std::string::npos) << m;
  c = GoodCase();
  c.options.die_diameter_mm = 0;
  c.scan.model.xc = 200;  // the aperture centre far off the markers' axis
  EXPECT_NE(Refusal(c).find("200 mm off its axis"), std::string::npos) << Refusal(c);
}

TEST(PhotoChecks, SteepModelIsRefused) {
  Case c = GoodCase();
  c.scan.fit.max_slope_deg = 89;
  const std::string m = Refusal(c);
  EXPECT_NE(m.find("slopes up to 89 deg, above 60 deg"), std::string::npos) << m;
  c.scan.fit.max_slope_deg = 59;
  EXPECT_EQ(Refusal(c), "");
}

}  // namespace
}  // namespace anamorph::scan
