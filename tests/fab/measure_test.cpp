#include "anamorph/fab/measure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anamorph/fab/distance.h"
#include "anamorph/fab/solids.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"

namespace anamorph::fab {
namespace {


TEST(Measure, SurfaceAreaOfABox) { EXPECT_NEAR(SurfaceArea(mesh::MakeBox({0, 0, 0}, {1, 2, 3})), 22.0, 1e-12); }

TEST(Measure, OverhangOfASphereIsTheLowerCap) {
  const double r = 20.0;
  const mesh::TriMesh sphere = mesh::MakeIcosphere(6, r);
  // Normals within 45 degrees of straight down: a cap of area 2 pi r^2 (1 - cos 45).
  const double cap = 2 * std::numbers::pi * r * r * (1.0 - std::cos(std::numbers::pi / 4));
  std::vector<bool> marked;
  const double area = OverhangArea(sphere, {}, &marked);
  EXPECT_NEAR(area, cap, 0.02 * cap);
  EXPECT_EQ(marked.size(), static_cast<std::size_t>(sphere.NumFaces()));
  // Built upside down (direction -Z) the same cap is on the other side.
  OverhangOptions flipped;
  flipped.build_direction = -Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(OverhangArea(sphere, flipped), cap, 0.02 * cap);
  // A steeper limit (60 degrees from vertical) leaves a smaller cap.
  OverhangOptions steep;
  steep.angle_deg = 60.0;
  EXPECT_NEAR(OverhangArea(sphere, steep), 2 * std::numbers::pi * r * r * (1.0 - std::cos(std::numbers::pi / 6)), 0.03 * cap);
}

TEST(Measure, BoxOnThePlateHasNoOverhang) {
  EXPECT_NEAR(OverhangArea(mesh::MakeBox({0, 0, 0}, {10, 10, 10}), {}), 0.0, 1e-12);
}

TEST(Measure, MassFromDensity) {
  EXPECT_NEAR(MassGrams(1000.0, 8.5), 8.5, 1e-12);  // 1 cm^3 of silicon bronze
}

TEST(Measure, BadOverhangAngleIsNamed) {
  OverhangOptions o;
  o.angle_deg = 95.0;
  try {
    o.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("angle_deg = 95"), std::string::npos) << e.what();
  }
}

TEST(Distance, HausdorffOfConcentricSpheres) {
  const mesh::TriMesh a = mesh::MakeIcosphere(4, 10.0), b = mesh::MakeIcosphere(4, 10.5);
  EXPECT_NEAR(HausdorffDistance(a, b), 0.5, 0.03);
  EXPECT_NEAR(HausdorffDistance(a, a), 0.0, 1e-9);
}

}  // namespace
}  // namespace anamorph::fab
