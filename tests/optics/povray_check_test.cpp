// The physical view checked by an independent renderer, POV-Ray 3.7 (issue
// 16): the refractive examples seen through POV-Ray's own dielectrics agree
// with their intended view as our tracer says, within 0.02, over the whole
// view (no mask). Small renders: POV-Ray takes a few seconds per image.
#include "anamorph/optics/povray_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "anamorph/optics/installation.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/viewing_zone.h"
#include "anamorph/optics/optimize.h"
#include "anamorph/optics/sculpt.h"

#include "error_message.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

using test_support::ExampleInstallation;

struct Check {
  double ours = 0, povray = 0;
};

Check CheckWithPovray(const Installation& inst, int size, const std::string& name) {
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = size;
  const SculptResult s = ComputeSculpt(inst, options);
  CameraSpec camera = s.installation.viewer;
  const std::string scene = PovrayScene(s.installation, BuildOpticalElements(s.installation), s.deformed.mesh, camera);
  const std::vector<int> physical =
      RenderFaceIdsWithPovray(scene, camera, test_support::AbsentOutputDir("povray", name));
  const Check c{s.stats.agreement, ImageAgreement(s.intended.face, physical, s.target, s.deformed.mesh.F, camera)};
  std::printf("%s: ours %.4f, POV-Ray %.4f\n", name.c_str(), c.ours, c.povray);
  return c;
}

TEST(PovrayCheck, SeesTheTargetWhereOurCameraDoes) {
  // No optics: POV-Ray's camera must put every face of the target where ours does.
  Installation inst = LoadInstallation(ExampleInstallation("glass-spheres"));
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = 96;
  const SculptResult s = ComputeSculpt(inst, options);
  Installation bare = s.installation;
  bare.optics.clear();
  const std::vector<int> direct = RenderFaceIdsWithPovray(PovrayScene(bare, {}, s.target, bare.viewer), bare.viewer,
                                                          test_support::AbsentOutputDir("povray", "direct"));
  EXPECT_GT(ImageAgreement(s.intended.face, direct, s.target, s.target.F, bare.viewer), 0.99);
  // ... and an image upside down or mirrored would not pass.
  std::vector<int> flipped(direct.size());
  for (int y = 0; y < 96; ++y) {
    for (int x = 0; x < 96; ++x) flipped[y * 96 + x] = direct[y * 96 + (95 - x)];
  }
  EXPECT_LT(ImageAgreement(s.intended.face, flipped, s.target, s.target.F, bare.viewer), 0.5);
}

// glass-spheres' knot with no optics, seen by its camera at size x size.
struct BareTarget {
  Installation inst;
  CameraSpec camera;
  mesh::TriMesh target;
};

BareTarget BareGlassSpheresTarget(int size) {
  BareTarget b{LoadInstallation(ExampleInstallation("glass-spheres")), {}, {}};
  b.inst.optics.clear();
  b.camera = b.inst.viewer;
  b.camera.width = b.camera.height = size;
  b.target = BuildTargetSculpture(b.inst);
  return b;
}

// POV-Ray runs without a shell: a folder with a quote and a space in its
// name used to break the command line.
TEST(PovrayCheck, RendersInAFolderWhoseNameHasAQuote) {
  const auto [inst, camera, target] = BareGlassSpheresTarget(24);
  const std::vector<int> faces = RenderFaceIdsWithPovray(PovrayScene(inst, {}, target, camera), camera,
                                                         test_support::AbsentOutputDir("povray", "Jo's piece"));
  ASSERT_EQ(faces.size(), 24u * 24u);
  EXPECT_GT(std::count_if(faces.begin(), faces.end(), [](int f) { return f >= 0; }), 24 * 24 / 20);
}

TEST(PovrayCheck, BarycentricColoursNameThePointSeenToAHundredthOfAPixel) {
  // No optics: each pixel's target point, from POV-Ray's face and
  // barycentric colours, projects back onto the pixel's own centre.
  const auto [inst, camera, target] = BareGlassSpheresTarget(96);
  const PovrayView seen =
      RenderPhysicalViewWithPovray(inst, {}, target, camera, test_support::AbsentOutputDir("povray", "barycentric"));
  const ViewBuffer intended = RenderIntended(MeshScene(target), Camera(camera));
  const ImageErrors e = PovrayImageErrors(intended.face, seen, target, target.F, camera);
  std::printf("direct: %d pixels, median %.4f px, p95 %.4f px\n", e.both_pixels, e.median_px, e.p95_px);
  EXPECT_GT(e.both_pixels, 96 * 96 / 20);
  EXPECT_LT(e.median_px, 0.01);
  EXPECT_LT(e.p95_px, 0.05);
  // A camera 2 % wider than the one rendered, or corners out of order, reads wrong.
  CameraSpec wider = camera;
  wider.fov_deg *= 1.02;
  EXPECT_GT(PovrayImageErrors(intended.face, seen, target, target.F, wider).median_px, 0.2);
  mesh::Faces rotated = target.F;
  rotated.col(0).swap(rotated.col(1));
  rotated.col(1).swap(rotated.col(2));
  EXPECT_GT(PovrayImageErrors(intended.face, seen, target, rotated, camera).median_px, 0.2);
}

// Issue 15: a convex ball with the target inside its realisable volume,
// sculpted with stereo placement, is right for each eye of a pair (+-32 mm)
// as POV-Ray sees it, at 384^2; the same knot placed by delta/mu for the
// design eye alone (the mono figure) is worse off-centre.
struct PairErrors {
  ImageErrors left, centre, right;
};

PairErrors ErrorsFromAPairOfEyes(Installation inst, const std::string& name) {
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = 384;
  const SculptResult s = ComputeSculpt(std::move(inst), options);
  ViewingZoneGrid pair;
  pair.half_extent_mm = Eigen::Vector3d(32, 0, 0);
  pair.points = Eigen::Vector3i(3, 1, 1);
  const std::vector<CameraSpec> eyes = ZoneCameras(pair, s.installation.viewer);
  const MeshScene target(s.target);
  std::vector<ImageErrors> e;
  for (size_t k = 0; k < eyes.size(); ++k) {
    const PovrayView seen =
        RenderPhysicalViewWithPovray(s.installation, BuildOpticalElements(s.installation), s.deformed.mesh, eyes[k],
                                     test_support::AbsentOutputDir("povray", name + "_eye" + std::to_string(k)));
    e.push_back(PovrayImageErrors(RenderIntended(target, Camera(eyes[k])).face, seen, s.target, s.deformed.mesh.F, eyes[k]));
    std::printf("%s, eye %+.0f mm: %d pixels, median %.3f px, p95 %.3f px\n", name.c_str(),
                pair.Offset(static_cast<int>(k), 0, 0).x(), e.back().both_pixels,
                e.back().median_px, e.back().p95_px);
  }
  return {e[0], e[1], e[2]};
}

TEST(PovrayCheck, SphereMirrorStereoIsRightForEachEyeOfAPair) {
  const Installation stereo = LoadInstallation(ExampleInstallation("sphere-mirror-stereo"));
  ASSERT_EQ(stereo.deformation.placement, VertexPlacement::kStereo);
  const PairErrors s = ErrorsFromAPairOfEyes(stereo, "stereo");
  for (const ImageErrors& e : {s.left, s.centre, s.right}) {
    EXPECT_GT(e.both_pixels, 2000);
    EXPECT_LE(e.median_px, 0.5);  // measured 0.020 left, 0.005 at the design eye, 0.019 right
    EXPECT_LE(e.p95_px, 0.2);     // measured 0.05
  }
  Installation mono = stereo;
  mono.deformation.placement = VertexPlacement::kDelta;
  const PairErrors m = ErrorsFromAPairOfEyes(mono, "mono");
  EXPECT_LT(m.centre.median_px, 0.5);
  // measured 0.24 px each side for delta/mu (0.002 at the design eye), 0.02 for stereo
  EXPECT_GT(m.left.median_px, 4 * s.left.median_px);
  EXPECT_GT(m.right.median_px, 4 * s.right.median_px);
}

TEST(PovrayCheck, AMissingRendererIsAClearError) {
  Installation inst = LoadInstallation(ExampleInstallation("glass-spheres"));
  CameraSpec camera = inst.viewer;
  camera.width = camera.height = 8;
  PovrayOptions options;
  options.program = "anamorph-no-such-povray";
  const std::string message = test_support::MessageOf([&] {
    RenderFaceIdsWithPovray("", camera, test_support::AbsentOutputDir("povray", "missing"), options);
  });
  EXPECT_NE(message.find("cannot start 'anamorph-no-such-povray'"), std::string::npos) << message;
}

TEST(PovrayCheck, WaterJarAgreesAsOurTracerSays) {
  const Check c = CheckWithPovray(LoadInstallation(ExampleInstallation("water-jar")), 128, "water_jar");
  EXPECT_GE(c.povray, 0.9);
  EXPECT_NEAR(c.povray, c.ours, 0.02);
}

TEST(PovrayCheck, GlassSpheresAgreeAsOurTracerSaysBeforeAndAfterOptimize) {
  const Check before = CheckWithPovray(LoadInstallation(ExampleInstallation("glass-spheres")), 128, "glass_spheres");
  EXPECT_NEAR(before.povray, before.ours, 0.02);
  EXPECT_LT(before.povray, 0.88);
  OptimizeOptions options;
  options.quiet = true;
  options.budget = 60;
  options.width = options.height = 128;
  const fs::path out = test_support::AbsentOutputDir("povray", "glass_spheres_optimized");
  RunOptimize(ExampleInstallation("glass-spheres"), out, options);
  const Check after = CheckWithPovray(LoadInstallation(out / "installation.json"), 128, "glass_spheres_after");
  EXPECT_GE(after.povray, 0.9);
  EXPECT_NEAR(after.povray, after.ours, 0.02);
}

}  // namespace
}  // namespace anamorph::optics
