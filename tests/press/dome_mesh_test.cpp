#include "anamorph/press/dome_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/validate.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/dome_prediction.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

TEST(DomeMesh, SphericalCapOverTheDie) {
  const double a = 500.0, h = 120.0;
  const mesh::TriMesh m = MakeDomeMesh(a, h, {64, 256});
  const double R = DomeRadius(a, h);
  double z_max = -1e9, rim_max = 0.0;
  for (int i = 0; i < m.NumVertices(); ++i) {
    const Eigen::Vector3d v = m.V.row(i);
    // On the sphere of radius R centred at (0, 0, h - R).
    EXPECT_NEAR((v - Eigen::Vector3d(0, 0, h - R)).norm(), R, 1e-6);
    z_max = std::max(z_max, v.z());
    EXPECT_GE(v.z(), -1e-9);
    rim_max = std::max(rim_max, std::hypot(v.x(), v.y()));
  }
  EXPECT_DOUBLE_EQ(z_max, h);
  EXPECT_NEAR(rim_max, a, 1e-6);
  // Outward (+Z side) winding: every face normal points up.
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    EXPECT_GT((p1 - p0).cross(p2 - p0).z(), 0.0) << f;
  }
  // Surface area of the cap: 2 pi R h.
  double area = 0.0;
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  EXPECT_NEAR(area, 2.0 * std::numbers::pi * R * h, 0.002 * 2.0 * std::numbers::pi * R * h);
  EXPECT_THROW(MakeDomeMesh(a, 0.0), Error);
  EXPECT_THROW(MakeDomeMesh(a, h, {0, 10}), Error);
}

TEST(DomePrediction, FiguresOfTheConfigurationsDomeAndItsFiles) {
  const PressConfig config = DefaultPressConfig();  // 1000 mm die, 1 mm 304, 120 mm
  const DomePrediction d = PredictDome(config);
  EXPECT_DOUBLE_EQ(d.height_mm, 120.0);
  EXPECT_NEAR(d.radius_of_curvature_mm, (500.0 * 500.0 + 120.0 * 120.0) / (2 * 120.0), 1e-9);
  EXPECT_GT(d.springback_mm, 0.0);
  EXPECT_NEAR(d.loaded_height_mm - d.springback_mm, d.height_mm, 1e-9);
  EXPECT_GT(d.forming_pressure_bar, 0.0);
  EXPECT_LT(d.forming_pressure_bar, d.instability_pressure_bar);
  EXPECT_LT(d.pole_thickness_mm, 1.0);
  EXPECT_NEAR(d.volume_l, CapVolume(500.0, 120.0) / 1e6, 1e-12);
  // From the loaded height: the same dome.
  DomePredictionOptions from_loaded;
  from_loaded.loaded_height_mm = d.loaded_height_mm;
  EXPECT_NEAR(PredictDome(config, from_loaded).height_mm, 120.0, 1e-6);

  const auto file = testing::TestOutDir("dome_prediction") / "sub" / "dome.ply";
  const std::string text = WriteDomePrediction(file, d);
  EXPECT_TRUE(std::filesystem::exists(file));
  std::ifstream in(file.parent_path() / "dome.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.dump(2) + "\n", text);
  EXPECT_EQ(j["faces"].get<int>(), d.mesh.NumFaces());
  EXPECT_DOUBLE_EQ(j["forming_pressure_bar"].get<double>(), d.forming_pressure_bar);
}

}  // namespace
}  // namespace anamorph::press
