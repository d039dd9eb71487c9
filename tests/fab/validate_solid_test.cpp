#include "anamorph/fab/validate_solid.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "sculptures.h"

namespace anamorph::fab {
namespace {

// Shells put together into one mesh; `true` turns a shell inside out.
mesh::TriMesh Shells(const std::vector<std::pair<mesh::TriMesh, bool>>& shells) {
  mesh::TriMesh out;
  int nv = 0, nf = 0;
  for (const auto& [m, flip] : shells) nv += m.NumVertices(), nf += m.NumFaces();
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  nv = nf = 0;
  for (const auto& [m, flip] : shells) {
    mesh::Faces f = m.F;
    if (flip) f.col(1).swap(f.col(2));
    out.V.middleRows(nv, m.NumVertices()) = m.V;
    out.F.middleRows(nf, m.NumFaces()) = (f.array() + nv).matrix();
    nv += m.NumVertices();
    nf += m.NumFaces();
  }
  return out;
}

mesh::TriMesh Ball(double radius, const Eigen::RowVector3d& centre = Eigen::RowVector3d::Zero()) {
  mesh::TriMesh m = mesh::MakeIcosphere(3, radius);
  m.V.rowwise() += centre;
  return m;
}

// A sculpture with every 7th vertex pushed about and every 50th moved onto its
// neighbour: crossing, touching and folded faces of every kind.
mesh::TriMesh Crumpled(int segments, int sides, double amount_mm) {
  mesh::TriMesh m = testing::MakeSculpture({.segments = segments, .sides = sides});
  for (int v = 0; v < m.NumVertices(); v += 7) {
    m.V.row(v) += amount_mm * Eigen::RowVector3d(std::sin(v), std::cos(1.3 * v), std::sin(2.1 * v));
  }
  for (int v = 0; v + 1 < m.NumVertices(); v += 50) m.V.row(v) = m.V.row(v + 1);
  return m;
}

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
  EXPECT_EQ(c.self_intersections, 126);  // CGAL's PMP::self_intersections finds 126 pairs
  EXPECT_FALSE(c.IsSolid());
}

TEST(ValidateSolid, SelfIntersectionsAreCountedAsCgalCountsThem) {
  // The counts of CGAL's PMP::self_intersections on the same meshes.
  EXPECT_EQ(ValidateSolid(Crumpled(120, 16, 0.8)).self_intersections, 702);
  const mesh::TriMesh large = Crumpled(500, 24, 1.0);  // 24 000 faces: split into slabs
  EXPECT_EQ(ValidateSolid(large).self_intersections, 5099);
  // The same on one thread (fewer slabs).
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(ValidateSolid(large).self_intersections, 5099);
}

TEST(ValidateSolid, NestedShellsMustAlternateInOrientation) {
  const SolidCheck shell = ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0), true}}));
  EXPECT_EQ(shell.components, 2);
  EXPECT_TRUE(shell.IsSolid());
  // A cavity wound outward is a second solid inside the first, not a void.
  const SolidCheck doubled = ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0), false}}));
  EXPECT_TRUE(doubled.closed && doubled.manifold && doubled.oriented && !doubled.self_intersecting);
  EXPECT_FALSE(doubled.bounds_volume);
  // A solid island inside the void, and two voids side by side.
  EXPECT_TRUE(ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0), true}, {Ball(4.0), false}})).IsSolid());
  EXPECT_FALSE(ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0), true}, {Ball(4.0), true}})).bounds_volume);
  EXPECT_TRUE(ValidateSolid(Shells({{Ball(20.0), false},
                                    {Ball(7.0, {9, 0, 0}), true},
                                    {Ball(3.0, {9, 0, 0}), false},
                                    {Ball(5.0, {-8, 0, 0}), true}}))
                  .IsSolid());
}

TEST(ValidateSolid, SeparateShellsMustBothFaceOutward) {
  EXPECT_TRUE(ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0, {30, 0, 0}), false}})).IsSolid());
  EXPECT_FALSE(ValidateSolid(Shells({{Ball(10.0), false}, {Ball(7.0, {30, 0, 0}), true}})).bounds_volume);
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
