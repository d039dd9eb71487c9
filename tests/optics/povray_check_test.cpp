// The physical view checked by an independent renderer, POV-Ray 3.7 (issue
// 16): the refractive examples seen through POV-Ray's own dielectrics agree
// with their intended view as our tracer says, within 0.02, over the whole
// view (no mask). Small renders: POV-Ray takes a few seconds per image.
#include "anamorph/optics/povray_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "anamorph/optics/installation.h"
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

// POV-Ray runs without a shell: a folder with a quote and a space in its
// name used to break the command line.
TEST(PovrayCheck, RendersInAFolderWhoseNameHasAQuote) {
  Installation inst = LoadInstallation(ExampleInstallation("glass-spheres"));
  inst.optics.clear();
  CameraSpec camera = inst.viewer;
  camera.width = camera.height = 24;
  const mesh::TriMesh target = BuildTargetSculpture(inst);
  const std::vector<int> faces = RenderFaceIdsWithPovray(PovrayScene(inst, {}, target, camera), camera,
                                                         test_support::AbsentOutputDir("povray", "Jo's piece"));
  ASSERT_EQ(faces.size(), 24u * 24u);
  EXPECT_GT(std::count_if(faces.begin(), faces.end(), [](int f) { return f >= 0; }), 24 * 24 / 20);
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
