#include "anamorph/mesh/primitives.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/validate.h"
#include "anamorph/mesh/vertex_normals.h"

namespace anamorph::mesh {
namespace {

TEST(Primitives, IcosphereVolumeAndCounts) {
  const TriMesh sphere = MakeIcosphere(5, 2.0);
  EXPECT_EQ(sphere.NumFaces(), 20 * 1024);
  EXPECT_EQ(sphere.NumVertices(), 10 * 1024 + 2);
  EXPECT_NEAR(SignedVolume(sphere.V, sphere.F), 4.0 / 3.0 * M_PI * 8.0, 0.01 * 4.0 / 3.0 * M_PI * 8.0);
  EXPECT_NO_THROW(ValidateMesh(sphere, "icosphere"));
}

TEST(Primitives, UvSphereIsOutwardAndClosed) {
  const TriMesh sphere = MakeUvSphere(64, 128, 1.0);
  EXPECT_NEAR(SignedVolume(sphere.V, sphere.F), 4.0 / 3.0 * M_PI, 0.01 * 4.0 / 3.0 * M_PI);
}

TEST(Primitives, AreaWeightedNormalsOfASpherePointOutward) {
  const TriMesh sphere = MakeIcosphere(4);
  const Vertices N = VertexNormals(sphere.V, sphere.F);
  const Eigen::VectorXd error = (N - sphere.N).rowwise().norm();
  EXPECT_LT(error.maxCoeff(), 1e-2);
  EXPECT_LT(error.mean(), 3e-3);
  // A flat fan: every normal is exactly the plane's.
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, -1, 0;
  Faces F(2, 3);
  F << 0, 1, 2, 0, 3, 1;
  const Vertices flat = VertexNormals(V, F);
  for (int v = 0; v < 4; ++v) EXPECT_EQ(flat.row(v), Eigen::RowVector3d(0, 0, 1));
}

TEST(Primitives, TorusKnotIsAClosedOutwardTube) {
  TorusKnotOptions options;
  const TriMesh knot = MakeTorusKnot(options);
  EXPECT_EQ(knot.NumVertices(), options.segments * options.sides);
  // Volume of a tube = length of the centre line * pi r^2 (Pappus); length from the mesh.
  double length = 0;
  for (int i = 0; i < options.segments; ++i) {
    const int j = (i + 1) % options.segments;
    length += (knot.V.middleRows(j * options.sides, options.sides).colwise().mean() -
               knot.V.middleRows(i * options.sides, options.sides).colwise().mean()).norm();
  }
  const double expected = length * M_PI * options.tube_radius * options.tube_radius;
  EXPECT_NEAR(SignedVolume(knot.V, knot.F), expected, 0.03 * expected);
  TorusKnotOptions bad;
  bad.tube_radius = 2.0;
  EXPECT_THROW(MakeTorusKnot(bad), Error);
}

}  // namespace
}  // namespace anamorph::mesh

namespace anamorph::mesh {
namespace {

TEST(Primitives, BoxIsClosedAndOutward) {
  const TriMesh box = MakeBox({1, 2, 3}, {2, 4, 6});
  EXPECT_EQ(box.NumFaces(), 12);
  EXPECT_NEAR(SignedVolume(box.V, box.F), 1.0 * 2.0 * 3.0, 1e-12);
  EXPECT_THROW(MakeBox({0, 0, 0}, {1, 0, 1}), Error);
}

}  // namespace
}  // namespace anamorph::mesh
