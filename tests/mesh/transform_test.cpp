#include "anamorph/mesh/transform.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"

namespace anamorph::mesh {
namespace {

TEST(Transform, SimilarityMovesScalesAndRotatesNormals) {
  const TriMesh sphere = MakeIcosphere(2);
  const Eigen::Affine3d T = MakeSimilarity({10, 20, 30}, {0.3, -0.2, 1.1}, 5.0);
  const TriMesh moved = Transformed(sphere, T);
  const Eigen::AlignedBox3d box = BoundingBox(moved.V);
  EXPECT_NEAR((box.center() - Eigen::Vector3d(10, 20, 30)).norm(), 0, 0.3);
  for (int v = 0; v < moved.NumVertices(); ++v) {
    const Eigen::Vector3d radial = (moved.V.row(v).transpose() - Eigen::Vector3d(10, 20, 30)) / 5.0;
    EXPECT_NEAR(radial.norm(), 1.0, 1e-12);
    EXPECT_NEAR(moved.N.row(v).dot(radial.transpose()), 1.0, 1e-12);
  }
  EXPECT_NEAR(SignedVolume(moved.V, moved.F), 125.0 * SignedVolume(sphere.V, sphere.F), 1e-9 * 125.0);
}

TEST(Transform, MirroringKeepsFacesOutward) {
  const TriMesh sphere = MakeIcosphere(2);
  Eigen::Affine3d mirror = Eigen::Affine3d::Identity();
  mirror.linear()(0, 0) = -1;
  const TriMesh mirrored = Transformed(sphere, mirror);
  EXPECT_GT(SignedVolume(mirrored.V, mirrored.F), 0);
  EXPECT_NEAR(SignedVolume(mirrored.V, mirrored.F), SignedVolume(sphere.V, sphere.F), 1e-12);
}

}  // namespace
}  // namespace anamorph::mesh
