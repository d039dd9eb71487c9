// Registration failure modes: a symmetric surface with no fixture, or a ring
// without asymmetric features (under-constrained), is refused, not returned wrong.
#include <gtest/gtest.h>

#include <iostream>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/fixture.h"
#include "anamorph/scan/register.h"
#include "anamorph/scan/simulate.h"

namespace anamorph::scan {
namespace {

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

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

}  // namespace
}  // namespace anamorph::scan
