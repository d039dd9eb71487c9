#include "anamorph/fab/repair_solid.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "anamorph/fab/distance.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"
#include "sculptures.h"

namespace anamorph::fab {
namespace {

TEST(RepairSolid, ValidSolidIsReturnedUnchanged) {
  const mesh::TriMesh sphere = mesh::MakeIcosphere(2, 10.0);
  RepairSummary summary;
  const mesh::TriMesh out = RepairSolid(sphere, {}, &summary);
  EXPECT_TRUE(summary.steps.empty());
  EXPECT_EQ(summary.hausdorff_mm, 0.0);
  EXPECT_EQ(out.V, sphere.V);
  EXPECT_EQ(out.F, sphere.F);
}

TEST(RepairSolid, SmallHoleIsFilledWithoutAlphaWrap) {
  const mesh::TriMesh holed = testing::MakeSculpture({.hole = true});
  ASSERT_FALSE(ValidateSolid(holed).closed);
  RepairSummary summary;
  RepairOptions options;
  options.alpha_wrap = false;
  const mesh::TriMesh out = RepairSolid(holed, options, &summary);
  const SolidCheck c = ValidateSolid(out);
  EXPECT_TRUE(c.IsSolid()) << (c.Problems().empty() ? "" : c.Problems().front());
  EXPECT_FALSE(summary.alpha_wrapped);
  // The patch is a few mm across and bulges little: well within tolerance.
  EXPECT_LT(summary.hausdorff_mm, 0.3);
  EXPECT_NEAR(c.volume_mm3, mesh::SignedVolume(testing::MakeSculpture({}).V, testing::MakeSculpture({}).F),
              0.001 * c.volume_mm3);
}

TEST(RepairSolid, FlippedAndDuplicatedFacesAreFixedCheaply) {
  mesh::TriMesh sphere = mesh::MakeIcosphere(3, 20.0);
  for (int f = 0; f < sphere.NumFaces(); f += 7) std::swap(sphere.F(f, 1), sphere.F(f, 2));
  sphere.F.conservativeResize(sphere.NumFaces() + 1, 3);
  sphere.F.row(sphere.NumFaces() - 1) = sphere.F.row(0);  // a duplicated face
  RepairSummary summary;
  RepairOptions options;
  options.alpha_wrap = false;
  const mesh::TriMesh out = RepairSolid(sphere, options, &summary);
  EXPECT_TRUE(ValidateSolid(out).IsSolid());
  EXPECT_EQ(out.NumFaces(), 1280);
  EXPECT_GT(mesh::SignedVolume(out.V, out.F), 0.0);
  EXPECT_LT(summary.hausdorff_mm, 1e-9);
}

TEST(RepairSolid, FoldedSculptureWithHoleBecomesAValidSolidWithinTolerance) {
  const testing::SculptureOptions sculpture{.size_mm = 60.0};
  testing::SculptureOptions broken = sculpture;
  broken.fold = broken.hole = true;
  const mesh::TriMesh damaged = testing::MakeSculpture(broken);
  const SolidCheck before = ValidateSolid(damaged);
  ASSERT_TRUE(before.self_intersecting);
  ASSERT_FALSE(before.closed);
  RepairOptions options;  // tolerance 0.3 mm
  RepairSummary summary;
  const mesh::TriMesh out = RepairSolid(damaged, options, &summary);
  const SolidCheck after = ValidateSolid(out);
  EXPECT_TRUE(after.closed);
  EXPECT_TRUE(after.manifold);
  EXPECT_FALSE(after.self_intersecting);
  EXPECT_TRUE(after.bounds_volume);
  EXPECT_GT(after.volume_mm3, 0.0);
  EXPECT_TRUE(summary.alpha_wrapped);
  EXPECT_LE(summary.hausdorff_mm, options.tolerance_mm);
  // Independent, finer estimates: every input point is near the result, and
  // every result point is near the undamaged sculpture.
  SamplingOptions fine;
  fine.spacing_mm = 0.05;
  const std::vector<double> to_result = DistancesToSurface(SampleSurface(damaged, fine), out);
  EXPECT_LE(*std::max_element(to_result.begin(), to_result.end()), options.tolerance_mm);
  const std::vector<double> to_clean = DistancesToSurface(SampleSurface(out, fine), testing::MakeSculpture(sculpture));
  EXPECT_LE(*std::max_element(to_clean.begin(), to_clean.end()), options.tolerance_mm);
}

// Two closed boxes that overlap, in one mesh: closed, 2-manifold and
// oriented, but passing through itself, as a folded sculpture does. The
// crossings are cut and the faces inside removed, without a wrap: the
// result is the union, exactly.
TEST(RepairSolid, SurfacePassingThroughItselfBecomesItsUnionWithoutAWrap) {
  const mesh::TriMesh a = mesh::MakeBox({0, 0, 0}, {20, 20, 20});
  const mesh::TriMesh b = mesh::MakeBox({10, 5, 5}, {30, 15, 15});
  mesh::TriMesh both;
  both.V.resize(a.NumVertices() + b.NumVertices(), 3);
  both.V << a.V, b.V;
  both.F.resize(a.NumFaces() + b.NumFaces(), 3);
  both.F << a.F, (b.F.array() + a.NumVertices()).matrix();
  const SolidCheck before = ValidateSolid(both);
  ASSERT_TRUE(before.closed && before.manifold && before.oriented);
  ASSERT_TRUE(before.self_intersecting);
  RepairOptions options;
  options.alpha_wrap = false;  // would throw if the cut did not give a solid
  RepairSummary summary;
  const mesh::TriMesh out = RepairSolid(both, options, &summary);
  const SolidCheck after = ValidateSolid(out);
  EXPECT_TRUE(after.IsSolid()) << (after.Problems().empty() ? "" : after.Problems().front());
  EXPECT_FALSE(summary.alpha_wrapped);
  EXPECT_TRUE(summary.self_intersections_resolved);
  // 8000 + 2000 - the 1000 they share. Removed: b's end and the first half of
  // its four sides inside a (5 x 100 mm2), and the patch of a's side inside b (100 mm2).
  EXPECT_NEAR(after.volume_mm3, 9000.0, 1e-6);
  EXPECT_NEAR(summary.inside_area_removed_mm2, 500.0 + 100.0, 1e-6);
  EXPECT_LT(summary.hausdorff_mm, 1e-6);  // the result lies on the input
  const auto step = std::find_if(summary.steps.begin(), summary.steps.end(),
                                 [](const RepairStep& s) { return s.name == "self_intersections"; });
  ASSERT_NE(step, summary.steps.end());
  EXPECT_NE(step->detail.find("crossing faces cut"), std::string::npos) << step->detail;
}

TEST(RepairSolid, OptionsAreChecked) {
  RepairOptions options;
  options.tolerance_mm = -1.0;
  try {
    options.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tolerance_mm = -1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::fab
