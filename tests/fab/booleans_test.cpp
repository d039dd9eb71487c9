// Base cut, drain holes and the shrink allowance: the booleans keep a valid solid.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anamorph/fab/base_cut.h"
#include "anamorph/fab/boolean.h"
#include "anamorph/fab/drain_holes.h"
#include "anamorph/fab/hollow.h"
#include "anamorph/fab/shrink.h"
#include "anamorph/fab/solids.h"
#include "anamorph/fab/validate_solid.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"

namespace anamorph::fab {
namespace {


TEST(Solids, CylinderAndBoxAreOutwardSolids) {
  const mesh::TriMesh c = MakeCylinder({0, 0, 0}, {0, 0, 10}, 2.0, 64);
  EXPECT_TRUE(ValidateSolid(c).IsSolid());
  // A regular 64-gon prism: (n/2) r^2 sin(2 pi / n) h.
  EXPECT_NEAR(mesh::SignedVolume(c.V, c.F), 32 * 4.0 * std::sin(2 * std::numbers::pi / 64) * 10.0, 1e-9);
  const mesh::TriMesh b = mesh::MakeBox({0, 0, 0}, {1, 2, 3});
  EXPECT_TRUE(ValidateSolid(b).IsSolid());
  EXPECT_NEAR(mesh::SignedVolume(b.V, b.F), 6.0, 1e-12);
}

TEST(BaseCut, SphereGetsAFlatFloor) {
  const mesh::TriMesh sphere = mesh::MakeUvSphere(128, 256, 20.0);
  double plane = 0.0;
  const mesh::TriMesh cut = CutBase(sphere, {.height_mm = 5.0}, &plane);
  EXPECT_TRUE(ValidateSolid(cut).IsSolid());
  EXPECT_NEAR(plane, -15.0, 1e-9);
  EXPECT_NEAR(mesh::BoundingBox(cut.V).min().z(), -15.0, 1e-9);
  // Sphere minus a cap of height 5: pi h^2 (3R - h) / 3.
  const double expected = mesh::SignedVolume(sphere.V, sphere.F) - std::numbers::pi * 25.0 * (60.0 - 5.0) / 3.0;
  EXPECT_NEAR(mesh::SignedVolume(cut.V, cut.F), expected, 0.005 * expected);
}

TEST(BaseCut, PlaneAboveThePartIsAnError) {
  EXPECT_THROW(CutBase(mesh::MakeIcosphere(2, 5.0), {.height_mm = 11.0}), Error);
}

TEST(DrainHoles, HoleAtTheLowestPointOpensTheCavity) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(5, 30.0);
  const HollowResult h = Hollow(sphere, {.wall_mm = 4.0});
  std::vector<DrainHole> holes;
  DrainHoleOptions options;  // 6 mm at the lowest point
  const mesh::TriMesh drilled = CutDrainHoles(h.shell, h.outer, h.cavity, 4.0, options, &holes);
  ASSERT_EQ(holes.size(), 1u);
  EXPECT_TRUE(holes[0].automatic);
  EXPECT_NEAR(holes[0].position.z(), -26.0, 0.3);  // the cavity's floor
  const SolidCheck c = ValidateSolid(drilled);
  EXPECT_TRUE(c.IsSolid()) << (c.Problems().empty() ? "" : c.Problems().front());
  EXPECT_EQ(c.components, 1);  // outer and cavity are now one surface
  // About a 6 mm disc times the 4 mm wall is gone.
  const double removed = mesh::SignedVolume(h.shell.V, h.shell.F) - c.volume_mm3;
  EXPECT_NEAR(removed, std::numbers::pi * 9.0 * 4.0, 0.2 * std::numbers::pi * 9.0 * 4.0);
}

TEST(DrainHoles, GivenPositionIsDrilledAlongTheNormal) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(5, 30.0);
  const HollowResult h = Hollow(sphere, {.wall_mm = 4.0});
  DrainHoleOptions options;
  options.at_lowest_points = false;
  options.positions = {Eigen::Vector3d(30.0, 0.0, 0.0)};
  std::vector<DrainHole> holes;
  const mesh::TriMesh drilled = CutDrainHoles(h.shell, h.outer, h.cavity, 4.0, options, &holes);
  ASSERT_EQ(holes.size(), 1u);
  EXPECT_NEAR(holes[0].direction.x(), -1.0, 0.01);
  const SolidCheck c = ValidateSolid(drilled);
  EXPECT_TRUE(c.IsSolid());
  EXPECT_EQ(c.components, 1);
}

TEST(Shrink, ScalesAboutTheFloorCentre) {
  const mesh::TriMesh box = mesh::MakeBox({0, 0, 5}, {10, 20, 30});
  Eigen::Vector3d origin;
  const mesh::TriMesh scaled = ApplyShrink(box, {.percent = 2.0}, &origin);
  EXPECT_TRUE(origin.isApprox(Eigen::Vector3d(5, 10, 5)));
  const Eigen::AlignedBox3d b = mesh::BoundingBox(scaled.V);
  EXPECT_NEAR(b.min().z(), 5.0, 1e-12);
  EXPECT_NEAR(b.sizes().x(), 10.2, 1e-12);
  EXPECT_NEAR(mesh::SignedVolume(scaled.V, scaled.F), 5000.0 * std::pow(1.02, 3), 1e-6);
  EXPECT_THROW(ApplyShrink(box, {.percent = 80.0}), Error);
}

}  // namespace
}  // namespace anamorph::fab
