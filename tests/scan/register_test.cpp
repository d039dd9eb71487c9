// Registration failure modes: a symmetric surface with no fixture, a ring
// without asymmetric features (under-constrained), or scans that do not
// overlap, are refused, not returned wrong.
#include <gtest/gtest.h>

#include <iostream>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/fixture.h"
#include "anamorph/scan/register.h"
#include "anamorph/scan/simulate.h"
#include "truth.h"
#include "error_message.h"

namespace anamorph::scan {
namespace {

using test_support::MessageOf;

TEST(ScanRegister, BareSymmetricDomeIsDegenerate) {
  // Only the spherical dome, already roughly aligned: ICP can slide it freely.
  SimulateOptions o;
  o.points_per_scan = 60000;
  o.max_rotation_deg = 0.5;
  o.max_translation_mm = 0.5;
  o.outlier_fraction = 0;
  o.ripple_amplitude_mm = 0;
  const SimulatedScans sim = SimulateScans(o);
  std::vector<PointCloud> domes;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Isometry3d fixture_from_scan = sim.scan_from_fixture[k].inverse();
    std::vector<int> keep;
    for (int i = 0; i < sim.scans[k].size(); ++i) {
      const Eigen::Vector3d q = fixture_from_scan * Eigen::Vector3d(sim.scans[k].P.row(i).transpose());
      if (std::hypot(q.x(), q.y()) < 140) keep.push_back(i);
    }
    domes.push_back(Select(sim.scans[k], keep));
  }
  std::vector<Fixture> fx = {FindFixture(domes[0]), FindFixture(domes[1])};
  const std::string msg = MessageOf([&] {
    RegistrationOptions ro;
    ro.assume_aligned = true;  // no fixture: the user says the scans share a frame
    const auto r = RegisterScans(domes, fx, ro);
    std::cout << "constraint " << r.constraint[0] << " " << r.constraint[1] << " contrast " << r.coarse_contrast[1] << "\n";
  });
  EXPECT_NE(msg.find("degenerate"), std::string::npos) << msg;
}

TEST(ScanRegister, RingWithoutAsymmetricFeaturesIsDegenerate) {
  // Evenly spaced bolts and no blocks: the rotation about the ring axis is
  // ambiguous and must be reported.
  SimulateOptions o;
  o.points_per_scan = 120000;
  o.blocks = 0;
  o.bolts = 0;
  const SimulatedScans sim = SimulateScans(o);
  std::vector<Fixture> fx = {FindFixture(sim.scans[0]), FindFixture(sim.scans[1])};
  const std::vector<PointCloud> two = {sim.scans[0], sim.scans[1]};
  const std::string msg = MessageOf([&] { RegisterScans(two, fx); });
  EXPECT_TRUE(msg.find("degenerate") != std::string::npos || msg.find("share no region") != std::string::npos) << msg;
}

TEST(ScanRegister, ScansThatDoNotOverlapAreRefused) {
  // Four 90 degree sectors without overlap; scan 0 against the opposite one.
  // Seed 1: the rotation search finds no shared fixture; seeds 6 and 25: a
  // spurious rotation slides the symmetric ring and dome onto each other and
  // only the final fixture check (bolts/blocks disagreeing) catches it.
  for (unsigned seed : {1u, 6u, 25u}) {
    SimulateOptions o;
    o.scans = 4;
    o.overlap = 0;
    o.points_per_scan = 100000;
    o.seed = seed;
    const SimulatedScans sim = SimulateScans(o);
    const std::vector<PointCloud> two = {sim.scans[0], sim.scans[2]};
    const std::vector<Fixture> fx = {FindFixture(two[0]), FindFixture(two[1])};
    const std::string msg = MessageOf([&] { RegisterScans(two, fx); });
    std::cout << "seed " << seed << ": " << msg << "\n";
    EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
    EXPECT_NE(msg.find("scan 1 ('simulated scan 2')"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("degenerate"), std::string::npos) << msg;
  }
}

TEST(ScanRegister, OverlappingScansPassTheFixtureCheck) {
  // The true alignment: every pair shares about 30 % and no fixture cell disagrees.
  SimulateOptions o;
  o.points_per_scan = 100000;
  o.seed = 3;
  const SimulatedScans sim = SimulateScans(o);
  std::vector<Fixture> fx;
  for (const auto& s : sim.scans) fx.push_back(FindFixture(s));
  const RegistrationSummary r = RegisterScans(sim.scans, fx);
  ASSERT_EQ(r.pairs.size(), 3u);
  for (const auto& p : r.pairs) {
    std::cout << "pair " << p.i << "-" << p.j << ": overlap " << p.overlap << " / " << p.reverse_overlap
              << ", fixture cells agree " << p.fixture_agree << ", disagree " << p.fixture_disagree << "\n";
    EXPECT_GT(std::min(p.overlap, p.reverse_overlap), 0.2);
    EXPECT_GE(p.fixture_agree, 10);
    EXPECT_LE(p.fixture_disagree, 0.05 * p.fixture_agree);
  }
}

TEST(ScanRegister, MarkersRecoverTheMotionsOfASymmetricFixture) {
  // A plain ring without bolts or blocks: the fixture leaves the rotation
  // about its axis free (refused below); 30 reference markers on the bench,
  // exported by the scanner with 0.03 mm noise, fix it.
  SimulateOptions o;
  o.points_per_scan = 100000;
  o.bolts = 0;
  o.blocks = 0;
  o.markers = 30;
  o.seed = 3;
  const SimulatedScans sim = SimulateScans(o);
  std::vector<Fixture> fx;
  for (const auto& s : sim.scans) fx.push_back(FindFixture(s));
  std::vector<PointCloud> bare = sim.scans;
  for (auto& s : bare) s.markers.clear();
  const std::string msg = MessageOf([&] { RegisterScans(bare, fx); });
  EXPECT_TRUE(msg.find("degenerate") != std::string::npos || msg.find("share no region") != std::string::npos) << msg;

  const RegistrationSummary r = RegisterScans(sim.scans, fx);
  for (int k = 1; k < 3; ++k) {
    const double mis = testing::MisalignmentRms(sim, k, r.first_from_scan[k], true);
    const double shift = testing::MisalignmentRms(sim, k, r.first_from_scan[k], false);
    std::cout << "scan " << k << ": coarse " << r.coarse_method[k] << ", " << sim.scans[k].markers.size()
              << " markers, surface misalignment " << mis << " mm, displacement " << shift << " mm, constraint "
              << r.constraint[k] << "\n";
    EXPECT_EQ(r.coarse_method[k], "markers");
    EXPECT_LE(mis, 0.05);
    EXPECT_LE(shift, 0.1);
  }
  for (const auto& p : r.pairs) {
    std::cout << "pair " << p.i << "-" << p.j << ": " << p.markers << " shared markers, rms " << p.marker_rms_mm << " mm\n";
    EXPECT_GE(p.markers, 3);
    EXPECT_LT(p.marker_rms_mm, 0.1);
  }
}

TEST(ScanRegister, AMovedMarkerIsNamed) {
  SimulateOptions o;
  o.points_per_scan = 60000;
  o.scans = 2;
  o.markers = 30;
  o.seed = 3;
  SimulatedScans sim = SimulateScans(o);
  // Marker present in both scans, moved by 5 mm in the second.
  std::string id;
  for (const auto& a : sim.scans[0].markers)
    for (auto& b : sim.scans[1].markers)
      if (a.id == b.id && id.empty()) id = b.id, b.p.x() += 5;
  ASSERT_FALSE(id.empty());
  std::vector<Fixture> fx = {FindFixture(sim.scans[0]), FindFixture(sim.scans[1])};
  const std::string msg = MessageOf([&] { RegisterScans(sim.scans, fx); });
  EXPECT_NE(msg.find("marker '" + id + "' lies"), std::string::npos) << msg;
  EXPECT_NE(msg.find("moved"), std::string::npos) << msg;
}

}  // namespace
}  // namespace anamorph::scan
