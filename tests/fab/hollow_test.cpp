#include "anamorph/fab/hollow.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anamorph/fab/validate_solid.h"
#include "anamorph/fab/wall_thickness.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"

namespace anamorph::fab {
namespace {

double BallVolume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

TEST(Hollow, HundredMillimetreSphereGetsAFourMillimetreWall) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(6, 50.0);
  HollowOptions options;  // 4 mm wall, 1 mm voxels
  const HollowResult h = Hollow(sphere, options);
  EXPECT_EQ(h.cavities, 1);
  EXPECT_DOUBLE_EQ(h.voxel_mm, 1.0);
  const WallThickness wall = MeasureShellWall(h.outer, h.cavity);
  // Fewer vertices than max_samples: every vertex of both surfaces counts.
  EXPECT_EQ(wall.samples, h.outer.NumVertices() + h.cavity.NumVertices());
  EXPECT_GE(wall.min_mm, 3.8);
  EXPECT_NEAR(wall.median_mm, 4.0, 0.1);
  const double analytic = BallVolume(50.0) - BallVolume(46.0);
  const double volume = mesh::SignedVolume(h.shell.V, h.shell.F);
  EXPECT_NEAR(volume, analytic, 0.01 * analytic);
  // The cavity is wound towards its void.
  EXPECT_LT(mesh::SignedVolume(h.cavity.V, h.cavity.F), 0.0);
  const SolidCheck c = ValidateSolid(h.shell);
  EXPECT_TRUE(c.IsSolid()) << (c.Problems().empty() ? "" : c.Problems().front());
  EXPECT_EQ(c.components, 2);
}

TEST(Hollow, WallThickerThanThePartIsAnError) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(4, 5.0);  // 10 mm ball
  HollowOptions options;
  options.wall_mm = 6.0;
  try {
    Hollow(sphere, options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("wall_mm = 6"), std::string::npos) << message;
    EXPECT_NE(message.find("larger than the part"), std::string::npos) << message;
  }
}

TEST(Hollow, OpenMeshIsRefused) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(3, 30.0);
  sphere.F.conservativeResize(sphere.NumFaces() - 2, 3);
  EXPECT_THROW(Hollow(sphere, {}), Error);
}

TEST(Hollow, VoxelTooCoarseForTheWallIsRejected) {
  HollowOptions options;
  options.voxel_mm = 3.0;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace anamorph::fab
