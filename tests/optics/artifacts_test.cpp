// Artifact classification (paper §3.3-3.5) on scenes whose artifacts are known.
#include "anamorph/optics/artifacts.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

ArtifactReport Analyse(const OpticsScene& scene, const Eigen::Vector3d& eye, const Eigen::Vector3d& look_at,
                       const mesh::TriMesh& target, double fov_deg = 30) {
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  const DeformResult deformed = PlaceDeformedVertices(target, paths, {});
  CameraSpec spec;
  spec.eye = eye;
  spec.look_at = look_at;
  spec.fov_deg = fov_deg;
  spec.width = spec.height = 200;
  const Camera camera(spec);
  const MeshScene target_scene(target), deformed_scene(deformed.mesh);
  return FindArtifacts(target, deformed, paths, RenderIntended(target_scene, camera),
                       RenderPhysical(scene, deformed_scene, camera, {}), camera, {});
}

mesh::TriMesh Ball(const Eigen::Vector3d& centre, double radius) {
  return mesh::Transformed(mesh::MakeIcosphere(3, radius), Eigen::Affine3d(Eigen::Translation3d(centre)));
}

OpticalElement WallMirror() {
  ShapeSpec plane;
  plane.type = ShapeType::kPlane;
  plane.width = plane.length = 2000;
  return testing::ShapeElement("wall", plane, Material::kMirror, 1,
                               Eigen::Affine3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
}

TEST(Artifacts, SculptureBetweenEyeAndMirrorOccludesUntilMovedAside) {
  const OpticsScene scene({WallMirror()});
  const Eigen::Vector3d eye(0, -1000, 0);
  // Behind the wall straight ahead: its mirror image stands in the line of sight.
  const ArtifactReport blocked = Analyse(scene, eye, {0, 0, 0}, Ball({0, 300, 0}, 60));
  EXPECT_GT(blocked.O, 200);
  // Moved up, its image no longer stands between the eye and the reflection
  // (and is outside the field of view around the reflection).
  const ArtifactReport clear = Analyse(scene, eye, {0, 0, 385}, Ball({0, 300, 500}, 60), 16);
  EXPECT_EQ(clear.O, 0);
  EXPECT_EQ(clear.R, 0);
  EXPECT_EQ(clear.P, 0);
  EXPECT_DOUBLE_EQ(clear.E, 0.0);
}

TEST(Artifacts, ConvexMirrorWithSculptureOffAxisHasNoUndesiredReflections) {
  ShapeSpec sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = 150;
  const OpticsScene scene({testing::ShapeElement("ball", sphere, Material::kMirror, 1, Eigen::Affine3d::Identity())});
  const ArtifactReport r = Analyse(scene, {0, -1200, 250}, {-12, 0, 8}, Ball({95, 0, -60}, 20), 15);
  EXPECT_EQ(r.R, 0);
  EXPECT_EQ(r.O, 0);
}

TEST(Artifacts, GlassSphereSeenNearItsRimHasDifferentPaths) {
  ShapeSpec sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = 100;
  const OpticsScene scene({testing::ShapeElement("ball", sphere, Material::kDielectric, 1.5, Eigen::Affine3d::Identity())});
  // A sculpture larger than the sphere's disk: near the rim, paths differ (and some reflect inside).
  const ArtifactReport r = Analyse(scene, {0, -1000, 0}, {0, 0, 0}, Ball({0, 400, 0}, 200), 16);
  EXPECT_GT(r.P, 0);
  EXPECT_NEAR(r.E, 0.1 * r.R + r.O + r.P, 1e-9);
}

TEST(Artifacts, WeightsAreChecked) {
  ArtifactOptions bad;
  bad.w_occlusion = -1;
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace anamorph::optics
