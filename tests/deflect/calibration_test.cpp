// Calibration from simulated photos against the simulator's true rig.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/simulate.h"

namespace anamorph::deflect {
namespace {

namespace fs = std::filesystem;

double RotationDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / std::numbers::pi;
}

TEST(DeflectCalibration, RecoversTheTrueRigFromItsPhotos) {
  const fs::path dir = fs::path(ANAMORPH_BINARY_DIR) / "test_scratch" / ("deflect_calibration_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  DomeOptions dome;
  dome.spacing_mm = 10;
  Simulate(MakeDome(dome), dir, SimulateOptions{});
  const Rig truth = LoadRig(dir / "true_rig.json");

  CalibrationReport report;
  const Rig rig = Calibrate(dir, CalibrateOptions{}, &report);
  const Camera &c = rig.camera, &t = truth.camera;
  std::cout << "fx " << c.fx << " (true " << t.fx << "), fy " << c.fy << ", cx " << c.cx << " (" << t.cx << "), cy " << c.cy << " ("
            << t.cy << "), k1 " << c.k1 << " (" << t.k1 << "), k2 " << c.k2 << " (" << t.k2 << ")\n"
            << "camera centre error " << (c.Center() - t.Center()).norm() << " mm, rotation error "
            << RotationDeg(c.world_from_camera.linear(), t.world_from_camera.linear()) << " deg\n"
            << "screen origin error " << (rig.screen.world_from_screen.translation() - truth.screen.world_from_screen.translation()).norm()
            << " mm, rotation error " << RotationDeg(rig.screen.world_from_screen.linear(), truth.screen.world_from_screen.linear())
            << " deg\nrms: intrinsics " << report.intrinsics_rms_px << " px, markers " << report.markers_rms_px << " px, screen "
            << report.screen_rms_px << " px\n";
  // Measured on this simulation: fx -0.33 %, camera centre 4.2 mm / 0.19 deg, screen 9.6 mm /
  // 0.30 deg off; the markers' and the reflected screen's fits within 0.9 and 0.2 px. The
  // bounds catch a broken step (a mirrored screen frame read 23 deg and 42 mm off).
  EXPECT_NEAR(c.fx / t.fx, 1, 0.005);
  EXPECT_NEAR(c.k1, t.k1, 0.005);
  EXPECT_LT((c.Center() - t.Center()).norm(), 8.0);
  EXPECT_LT(RotationDeg(c.world_from_camera.linear(), t.world_from_camera.linear()), 0.4);
  EXPECT_LT((rig.screen.world_from_screen.translation() - truth.screen.world_from_screen.translation()).norm(), 15.0);
  EXPECT_LT(RotationDeg(rig.screen.world_from_screen.linear(), truth.screen.world_from_screen.linear()), 0.6);
  EXPECT_LT(report.markers_rms_px, 1.5);
  EXPECT_LT(report.screen_rms_px, 0.5);
  EXPECT_EQ(report.markers_found, 4);
  EXPECT_EQ(report.views_used, 10);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::deflect
