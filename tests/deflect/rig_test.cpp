#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/deflect/rig.h"
#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/error.h"

namespace anamorph::deflect {
namespace {

namespace fs = std::filesystem;

TEST(DeflectRig, CameraProjectionInvertsItsRays) {
  Camera c = SimulateOptions::DefaultCamera();
  c.world_from_camera.translation() = Eigen::Vector3d(10, -20, 1000);
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 511), Eigen::Vector2d(320.25, 17.5)}) {
    const Eigen::Vector3d p = c.Center() + 800 * c.Ray(px.x(), px.y());
    const auto back = c.Project(p);
    ASSERT_TRUE(back);
    EXPECT_NEAR((*back - px).norm(), 0, 1e-6) << px.transpose();
  }
}

TEST(DeflectRig, RoundTripsThroughJsonAndRejectsUnknownKeys) {
  const fs::path dir = fs::temp_directory_path() / ("deflect_rig_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Rig rig;
  rig.camera = SimulateOptions::DefaultCamera();
  rig.camera.world_from_camera = Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  rig.screen.world_from_screen.translation() = Eigen::Vector3d(-100, 50, 1280);
  rig.calibrated = true;
  rig.reference.markers.push_back({7, {{0, 0, 0}, {1, 0, 0}, {1, -1, 0}, {0, -1, 0}}});
  SaveRig(dir / "rig.json", rig);
  const Rig back = LoadRig(dir / "rig.json");
  EXPECT_TRUE(back.calibrated);
  EXPECT_NEAR((back.camera.world_from_camera.matrix() - rig.camera.world_from_camera.matrix()).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(back.camera.k1, rig.camera.k1);
  ASSERT_EQ(back.reference.markers.size(), 1u);
  EXPECT_EQ(back.reference.markers[0].id, 7);

  std::ofstream(dir / "bad.json") << R"({"units": {"length": "mm"}, "camera": {"fx_px": 500, "focal": 3}})";
  try {
    LoadRig(dir / "bad.json");
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera: unknown key \"focal\""), std::string::npos) << e.what();
  }
  std::ofstream(dir / "bad2.json") << R"({"fringes": {"periods_px": [24, 192, 2048]}})";
  EXPECT_THROW(LoadRig(dir / "bad2.json"), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::deflect
