// Stretch limiting: the Jacobian stretch of a face, and what tearing off the
// faces stretched near the glass spheres' rims does to the artifact energy.
#include <gtest/gtest.h>

#include <filesystem>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

TEST(Stretch, FaceStretchIsTheLargerSingularValueOfTheMap) {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 1, 0);
  // A rigid motion stretches nothing.
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(5, -3, 8);
  EXPECT_NEAR(FaceStretch(a, b, c, rotation * a + shift, rotation * b + shift, rotation * c + shift), 1.0, 1e-12);
  // Scaling x by 3 and y by 0.5: the larger singular value is 3.
  const Eigen::Vector3d s(3, 0.5, 1);
  EXPECT_NEAR(FaceStretch(a, b, c, a.cwiseProduct(s), b.cwiseProduct(s), c.cwiseProduct(s)), 3.0, 1e-12);
  // A shear x += 4 y: J'J = [[1, 4], [4, 17]], eigenvalues 9 +- sqrt(80).
  auto shear = [](const Eigen::Vector3d& p) { return Eigen::Vector3d(p.x() + 4 * p.y(), p.y(), p.z()); };
  EXPECT_NEAR(FaceStretch(a, b, c, shear(a), shear(b), shear(c)), std::sqrt(9 + std::sqrt(80.0)), 1e-12);
  // Collapsed targets have no stretch to measure.
  EXPECT_EQ(FaceStretch(a, b, 2 * b, a, b, c), 0.0);
}

TEST(Stretch, MaxStretchIsCheckedAndReadFromTheInstallation) {
  DeformOptions options;
  options.max_stretch = 0.5;
  EXPECT_THROW(options.Check(), Error);
  options.max_stretch = 0;
  EXPECT_NO_THROW(options.Check());
  const Installation inst =
      LoadInstallation(fs::path(ANAMORPH_SOURCE_DIR) / "examples" / "glass-spheres" / "installation.json");
  EXPECT_GT(inst.deformation.max_stretch, 1.0);
}

TEST(Stretch, StretchLimitAndShadowPolicyLowerTheArtifactEnergyOfGlassSpheresTenfold) {
  const Installation inst =
      LoadInstallation(fs::path(ANAMORPH_SOURCE_DIR) / "examples" / "glass-spheres" / "installation.json");
  const SculptOptions render{.width = 256, .height = 256, .quiet = true};
  Installation neither = inst;
  neither.deformation.max_stretch = 0;
  neither.deformation.keep_in_shadow = false;
  Installation stretch_only = neither;
  stretch_only.deformation.max_stretch = inst.deformation.max_stretch;
  const SculptResult before = ComputeSculpt(neither, render);
  const SculptResult limited = ComputeSculpt(stretch_only, render);
  const SculptResult after = ComputeSculpt(inst, render);
  EXPECT_EQ(before.deformed.stretched_faces, 0);
  EXPECT_EQ(before.deformed.shadowed_vertices, 0);
  // Without the shadow policy the rim faces stretch into tubes: tearing them
  // off takes few faces and does not raise E.
  EXPECT_GT(limited.deformed.stretched_faces, 0);
  EXPECT_LT(limited.deformed.stretched_faces, before.deformed.mesh.NumFaces() / 20);
  EXPECT_LE(limited.artifacts.E, before.artifacts.E);
  // The fans behind the balls, seen directly past them, are what E counts
  // most: kept inside the shadow they are gone.
  EXPECT_GT(after.deformed.shadowed_vertices, 0);
  EXPECT_GT(before.artifacts.E, 0);
  EXPECT_LE(after.artifacts.E * 10, before.artifacts.E) << "E " << before.artifacts.E << " -> " << after.artifacts.E;
  EXPECT_GT(after.stats.agreement, before.stats.agreement + 0.3);
}

}  // namespace
}  // namespace anamorph::optics
