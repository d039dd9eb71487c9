// Artifact classification (paper §3.3-3.5) on scenes whose artifacts are known.
#include "anamorph/optics/artifacts.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/view_images.h"
#include "anamorph/mesh/image_file.h"
#include "test_support.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

ArtifactReport Analyse(const OpticsScene& scene, const Eigen::Vector3d& eye, const Eigen::Vector3d& look_at,
                       const mesh::TriMesh& target, double fov_deg = 30, const DeformOptions& options = {}) {
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  const DeformResult deformed = PlaceDeformedVertices(target, paths, options);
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

// R pixels seen in the mirror (not the deformed sculpture seen directly).
struct ReflectedR {
  int reflected = 0, direct = 0;
  int mirror = 0;  // pixels whose ray meets the dome
};

ReflectedR ConcaveDomeR(double delta) {
  ShapeSpec cap;
  cap.type = ShapeType::kSphericalCap;
  cap.radius = 1000;  // focal length 500 mm
  cap.aperture = 1000;
  const OpticsScene scene({testing::ShapeElement("dome", cap, Material::kMirror, 1,
                                                 Eigen::Affine3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())))});
  const Eigen::Vector3d eye(0, -2500, 0);
  const mesh::TriMesh target = Ball({0, 300, 0}, 60);
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  DeformOptions options;
  options.delta = delta;
  const DeformResult deformed = PlaceDeformedVertices(target, paths, options);
  CameraSpec spec;
  spec.eye = eye;
  spec.look_at = Eigen::Vector3d::Zero();
  spec.fov_deg = 24;
  spec.width = spec.height = 200;
  const Camera camera(spec);
  const ViewBuffer physical = RenderPhysical(scene, MeshScene(deformed.mesh), camera, {});
  const ArtifactReport r = FindArtifacts(target, deformed, paths, RenderIntended(MeshScene(target), camera), physical,
                                         camera, {});
  ReflectedR out;
  for (size_t i = 0; i < r.pixel_class.size(); ++i) {
    out.mirror += physical.via_optics[i];
    if (r.pixel_class[i] != kReflection) continue;
    (physical.via_optics[i] ? out.reflected : out.direct)++;
  }
  return out;
}

TEST(Artifacts, ConcaveMirrorShowsUndesiredReflectionsOnlyBeyondItsFocalPoint) {
  // The eye 2.5 m before a dome of radius 1 m: its reflected rays converge
  // 625 mm before the dome (1/2500 + 1/s = 2/1000). Deformed sculpture
  // 250-370 mm before the dome, inside the 500 mm focal length: one image.
  const ReflectedR near = ConcaveDomeR(1.2);
  EXPECT_EQ(near.reflected, 0);
  EXPECT_EQ(near.direct, 0);
  // 540-660 mm before it, beyond the focal point and around the point the
  // rays converge to: every ray the dome sends back meets the sculpture, so
  // it fills the whole dome, not just the intended silhouette (paper Fig. 9).
  const ReflectedR far = ConcaveDomeR(2.6);
  EXPECT_GT(far.mirror, 25000);
  EXPECT_GT(far.reflected, 0.8 * far.mirror);
  EXPECT_EQ(far.direct, 0);
}

TEST(Artifacts, GlassSphereSeenNearItsRimHasDifferentPaths) {
  ShapeSpec sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = 100;
  const OpticsScene scene({testing::ShapeElement("ball", sphere, Material::kDielectric, 1.5, Eigen::Affine3d::Identity())});
  // A sculpture larger than the sphere's disk: near the rim, paths differ
  // (and some reflect inside). Left open: the faces seen that way are the
  // spikes of the tear, which capping removes first.
  DeformOptions open;
  open.cap_torn = false;
  const ArtifactReport r = Analyse(scene, {0, -1000, 0}, {0, 0, 0}, Ball({0, 400, 0}, 200), 16, open);
  EXPECT_GT(r.P, 0);
  EXPECT_NEAR(r.E, 0.1 * r.R + r.O + r.P, 1e-9);
  const ArtifactReport capped = Analyse(scene, {0, -1000, 0}, {0, 0, 0}, Ball({0, 400, 0}, 200), 16);
  std::printf("open: R %d O %d P %d; capped: R %d O %d P %d\n", r.R, r.O, r.P, capped.R, capped.O, capped.P);
}

TEST(Artifacts, WeightsAreChecked) {
  ArtifactOptions bad;
  bad.w_occlusion = -1;
  EXPECT_THROW(bad.Check(), Error);
  ArtifactOptions disparity;
  disparity.w_disparity = -0.5;
  try {
    disparity.Check();
    ADD_FAILURE() << "a negative disparity weight was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("artifacts.w_disparity = -0.5"), std::string::npos) << e.what();
  }
}

// The legend of a small preview with every class and large counts still
// fits inside the picture: text to within 8 px of its right edge, not past it.
TEST(ArtifactPng, TheLegendFitsASmallPreview) {
  CameraSpec spec;
  spec.width = spec.height = 256;
  const Camera camera(spec);
  ViewBuffer physical;
  physical.width = physical.height = 256;
  physical.face.assign(256 * 256, -1);
  ArtifactReport report;
  report.width = report.height = 256;
  report.pixel_class.assign(256 * 256, kNoArtifact);
  report.R = 12345;
  report.O = 23456;
  report.P = 34567;
  report.D = 45678;
  report.E = 99999;
  const std::filesystem::path out = test_support::EmptyOutputDir("artifacts", "legend") / "view_artifacts.png";
  WriteArtifactPng(out, mesh::Vertices(0, 3), mesh::Faces(0, 3), physical, camera, report);
  const cv::Mat image = ReadColourImage(out);
  int text = 0, past_edge = 0;
  for (int y = image.rows - 30; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      const bool white = p[0] > 150 && p[1] > 150 && p[2] > 150;
      text += white;
      past_edge += white && x >= image.cols - 6;
    }
  }
  EXPECT_GT(text, 200);
  EXPECT_EQ(past_edge, 0);
}

}  // namespace
}  // namespace anamorph::optics
