#include "anamorph/fab/validate_solid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "sculptures.h"

namespace anamorph::fab {
namespace {

TEST(ValidateSolid, SphereIsAValidSolid) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(3, 10.0);
  const SolidCheck c = ValidateSolid(sphere);
  EXPECT_TRUE(c.IsSolid());
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.oriented);
  EXPECT_FALSE(c.self_intersecting);
  EXPECT_TRUE(c.bounds_volume);
  EXPECT_EQ(c.components, 1);
  EXPECT_EQ(c.triangles, 1280);
  EXPECT_NEAR(c.volume_mm3, 4.0 / 3.0 * M_PI * 1000.0, 0.02 * 4188.8);
  EXPECT_TRUE(c.Problems().empty());
}

TEST(ValidateSolid, MissingFaceMakesItOpen) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(2, 10.0);
  sphere.F.conservativeResize(sphere.NumFaces() - 1, 3);
  const SolidCheck c = ValidateSolid(sphere);
  EXPECT_FALSE(c.closed);
  EXPECT_EQ(c.border_edges, 3);
  EXPECT_FALSE(c.bounds_volume);
  EXPECT_FALSE(c.IsSolid());
}

TEST(ValidateSolid, FlippedFaceIsMisoriented) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(2, 10.0);
  std::swap(sphere.F(5, 1), sphere.F(5, 2));
  const SolidCheck c = ValidateSolid(sphere);
  EXPECT_TRUE(c.closed);
  EXPECT_FALSE(c.oriented);
  EXPECT_EQ(c.misoriented_edges, 3);
  EXPECT_FALSE(c.IsSolid());
}

TEST(ValidateSolid, InsideOutSphereDoesNotBoundAVolume) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(2, 10.0);
  sphere.F.col(1).swap(sphere.F.col(2));
  const SolidCheck c = ValidateSolid(sphere);
  EXPECT_TRUE(c.closed && c.manifold && c.oriented);
  EXPECT_LT(c.volume_mm3, 0.0);
  EXPECT_FALSE(c.bounds_volume);
}

TEST(ValidateSolid, OverlappingSpheresSelfIntersect) {
  const mesh::TriMesh a = mesh::MakeIcosphere(2, 10.0);
  mesh::TriMesh both;
  both.V.resize(2 * a.NumVertices(), 3);
  both.V << a.V, (a.V.rowwise() + Eigen::RowVector3d(8.0, 0.0, 0.0));
  both.F.resize(2 * a.NumFaces(), 3);
  both.F << a.F, (a.F.array() + a.NumVertices()).matrix();
  const SolidCheck c = ValidateSolid(both);
  EXPECT_EQ(c.components, 2);
  EXPECT_TRUE(c.self_intersecting);
  EXPECT_GT(c.self_intersections, 10);
  EXPECT_FALSE(c.IsSolid());
}

TEST(ValidateSolid, NonManifoldEdgeIsFound) {
  // Two tetrahedra sharing one edge: that edge has four faces.
  mesh::TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  // tetra A
      0, 1, 4, 0, 5, 1, 0, 4, 5, 1, 5, 4;      // tetra B shares edge 0-1
  const SolidCheck c = ValidateSolid(m);
  EXPECT_EQ(c.non_manifold_edges, 1);
  EXPECT_FALSE(c.manifold);
}

TEST(ValidateSolid, FoldedSculptureSelfIntersects) {
  const mesh::TriMesh folded = testing::MakeSculpture({.fold = true});
  const SolidCheck c = ValidateSolid(folded);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.self_intersecting);
  const SolidCheck clean = ValidateSolid(testing::MakeSculpture({}));
  EXPECT_TRUE(clean.IsSolid()) << clean.self_intersections;
}

TEST(ValidateSolid, NanCoordinateIsAnError) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(1, 10.0);
  sphere.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    ValidateSolid(sphere, {}, "test mesh");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::fab
