// Edge topology of indexed triangle meshes: holes, their loops, edges shared
// by too many faces, winding and pieces.
#include "anamorph/mesh/analyse_edges.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "anamorph/mesh/primitives.h"

namespace anamorph::mesh {
namespace {

// `mesh` without the faces listed.
Faces WithoutFaces(const TriMesh& mesh, const std::vector<int>& removed) {
  Faces F(mesh.NumFaces() - static_cast<int>(removed.size()), 3);
  int row = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    if (std::find(removed.begin(), removed.end(), f) == removed.end()) F.row(row++) = mesh.F.row(f);
  }
  return F;
}

// Two faces of `mesh` that share no vertex.
std::pair<int, int> ApartFaces(const TriMesh& mesh) {
  for (int g = 1; g < mesh.NumFaces(); ++g) {
    bool shared = false;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) shared = shared || mesh.F(0, a) == mesh.F(g, b);
    if (!shared) return {0, g};
  }
  return {0, 0};
}

TEST(AnalyseEdges, AClosedSphereHasNoBorder) {
  const TriMesh sphere = MakeIcosphere(2);
  const EdgeTopology t = AnalyseEdges(sphere.F, sphere.NumVertices());
  EXPECT_EQ(t.border_edges, 0);
  EXPECT_EQ(t.border_loops, 0);
  EXPECT_EQ(t.non_manifold_edges, 0);
  EXPECT_EQ(t.misoriented_edges, 0);
  EXPECT_EQ(t.non_manifold_vertices, 0);
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.Closed());
}

TEST(AnalyseEdges, EachHoleIsOneLoopOfItsBorderEdges) {
  const TriMesh sphere = MakeIcosphere(2);
  const auto [f, g] = ApartFaces(sphere);
  ASSERT_NE(f, g);
  const EdgeTopology one = AnalyseEdges(WithoutFaces(sphere, {f}), sphere.NumVertices());
  EXPECT_EQ(one.border_edges, 3);
  EXPECT_EQ(one.border_loops, 1);
  EXPECT_FALSE(one.Closed());
  const EdgeTopology two = AnalyseEdges(WithoutFaces(sphere, {f, g}), sphere.NumVertices());
  EXPECT_EQ(two.border_edges, 6);
  EXPECT_EQ(two.border_loops, 2);
  // Two neighbours removed: one hole of four edges.
  int neighbour = -1;
  for (int h = 1; h < sphere.NumFaces() && neighbour < 0; ++h) {
    int shared = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) shared += sphere.F(0, a) == sphere.F(h, b);
    if (shared == 2) neighbour = h;
  }
  const EdgeTopology merged = AnalyseEdges(WithoutFaces(sphere, {0, neighbour}), sphere.NumVertices());
  EXPECT_EQ(merged.border_edges, 4);
  EXPECT_EQ(merged.border_loops, 1);
}

TEST(AnalyseEdges, ARepeatedFaceMakesItsEdgesNonManifold) {
  const TriMesh box = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  Faces F(box.NumFaces() + 1, 3);
  F << box.F, box.F.row(0);
  const EdgeTopology t = AnalyseEdges(F, box.NumVertices());
  EXPECT_EQ(t.border_edges, 0);
  EXPECT_EQ(t.non_manifold_edges, 3);
  EXPECT_FALSE(t.Closed());
}

TEST(AnalyseEdges, CountsPiecesAndMisWoundNeighbours) {
  const TriMesh box = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  Faces F(2 * box.NumFaces(), 3);
  F << box.F, box.F.array() + box.NumVertices();
  const EdgeTopology two = AnalyseEdges(F, 2 * box.NumVertices());
  EXPECT_EQ(two.components, 2);
  EXPECT_EQ(two.face_component.front(), 0);
  EXPECT_EQ(two.face_component.back(), 1);
  Faces flipped = box.F;
  std::swap(flipped(0, 1), flipped(0, 2));
  EXPECT_EQ(AnalyseEdges(flipped, box.NumVertices()).misoriented_edges, 3);
}

}  // namespace
}  // namespace anamorph::mesh
