// Calibration from simulated photos against the simulator's true rig, on a
// seed the other tests do not use, and the slopes measured with that rig.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/decode.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/simulate.h"

namespace anamorph::deflect {
namespace {

namespace fs = std::filesystem;

double RotationDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / std::numbers::pi;
}

DomeOptions RippledDentedDome() {
  DomeOptions o;
  o.ripple_amplitude_mm = 0.1;
  o.dent_depth_mm = 0.005;
  return o;
}

// Mean angle (urad) between the decoded vertex normals and the true mirror's, over the measured vertices.
double MeanNormalErrorUrad(const DecodeResult& r, const DomeOptions& truth) {
  double sum = 0;
  int n = 0;
  for (int v = 0; v < r.mirror.NumVertices(); ++v) {
    if (!r.measured[v]) continue;
    const Eigen::Vector3d a = r.mirror.N.row(v).transpose().normalized(), b = truth.Normal(r.mirror.V(v, 0), r.mirror.V(v, 1));
    sum += std::atan2(a.cross(b).norm(), a.dot(b)) * 1e6;
    ++n;
  }
  return n ? sum / n : 1e9;
}

TEST(DeflectCalibration, RecoversTheTrueRigFromItsPhotos) {
  const fs::path dir = fs::path(ANAMORPH_BINARY_DIR) / "test_scratch" / ("deflect_calibration_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SimulateOptions o;
  o.seed = 5;  // the defaults and the measurement test use 1 and 2
  Simulate(MakeDome(RippledDentedDome()), dir, o);
  const Rig truth = LoadRig(dir / "true_rig.json");

  CalibrationReport report;
  const Rig rig = Calibrate(dir, CalibrateOptions{}, &report);
  const Camera &c = rig.camera, &t = truth.camera;
  const double camera_mm = (c.Center() - t.Center()).norm();
  const double camera_deg = RotationDeg(c.world_from_camera.linear(), t.world_from_camera.linear());
  const double screen_mm = (rig.screen.world_from_screen.translation() - truth.screen.world_from_screen.translation()).norm();
  const double screen_deg = RotationDeg(rig.screen.world_from_screen.linear(), truth.screen.world_from_screen.linear());
  std::cout << "fx " << c.fx << " (true " << t.fx << "), fy " << c.fy << ", cx " << c.cx << " (" << t.cx << "), cy " << c.cy << " ("
            << t.cy << "), k1 " << c.k1 << " (" << t.k1 << "), k2 " << c.k2 << " (" << t.k2 << ")\n"
            << "camera centre error " << camera_mm << " mm, rotation error " << camera_deg << " deg; screen origin error " << screen_mm
            << " mm, rotation error " << screen_deg << " deg\n"
            << CalibrationReportJson(report);
  // Measured over seeds 1, 2 (3 DN noise) and 5: fx within 0.012 %, the camera
  // centre 0.10-0.41 mm and 0.015-0.030 deg off, the screen 0.25-0.48 mm and
  // 0.024-0.026 deg. Before the corner convention and the refinement: fx -0.33 %,
  // 4.2 mm / 0.19 deg and 9.6 mm / 0.30 deg.
  EXPECT_NEAR(c.fx / t.fx, 1, 3e-4);
  EXPECT_NEAR(c.fy / t.fy, 1, 3e-4);
  EXPECT_LT(camera_mm, 1.0);
  EXPECT_LT(camera_deg, 0.06);
  EXPECT_LT(screen_mm, 1.2);
  EXPECT_LT(screen_deg, 0.06);
  EXPECT_EQ(report.views_used, 20);
  EXPECT_EQ(report.markers_found, 4);
  EXPECT_GT(report.edge_points, 300);
  EXPECT_GT(report.screen_points, 2000);
  EXPECT_LT(report.refined_charuco_rms_px, 0.05);
  EXPECT_LT(report.refined_edge_rms_px, 0.1);
  EXPECT_LT(report.refined_screen_rms_px, 0.08);
  // The half-way crossing of a blurred edge under the camera's response lies
  // on the dark side: the black squares look smaller (measured -0.12 px).
  EXPECT_LT(report.edge_offset_px, -0.05);
  EXPECT_GT(report.edge_offset_px, -0.3);

  // The done-when with this calibrated rig: mean normal error <= 0.005 deg over >= 90 %.
  SaveRig(dir / "rig.json", rig);
  const DecodeResult decoded = Decode(dir, MakeDome(DomeOptions{}), DecodeOptions{});
  const double error_urad = MeanNormalErrorUrad(decoded, RippledDentedDome());
  std::cout << "decoded with the calibrated rig: mean normal error " << error_urad << " urad, coverage " << 100 * decoded.coverage << "%\n";
  EXPECT_LE(error_urad, 87.3);
  EXPECT_GE(decoded.coverage, 0.90);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::deflect
