// The realisable volume and the size for two eyes, as the studio's API sends
// them: per-vertex flags and counts that agree with sculpt's, the box of full
// stereo placement as a direct computation gives it, with delta/mu too, and
// left alone by a delta change.
#include <gtest/gtest.h>

#include <algorithm>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/stereo_placement.h"
#include "anamorph/studio/editor_session.h"
#include "studio_fixture.h"

namespace anamorph::studio::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// What the studio should send, computed here from the optics library alone.
struct DirectStereo {
  std::string flags;
  Eigen::AlignedBox3d box;  // full stereo placement
};

DirectStereo ComputeDirectly(const optics::Installation& inst) {
  const optics::OpticsScene scene(optics::BuildOpticalElements(inst));
  const mesh::TriMesh target = optics::BuildTargetSculpture(inst);
  const optics::VertexPaths paths = optics::TraceVertexPaths(scene, inst.viewer.eye, target, inst.trace);
  const optics::StereoPlacement stereo =
      optics::PlaceForBothEyes(scene, inst.viewer, inst.deformation.ipd_mm, target, paths, inst.trace);
  optics::DeformOptions full = inst.deformation;
  full.placement = optics::VertexPlacement::kStereo;
  full.stereo_blend = 1;
  return {StereoFlags(stereo),
          mesh::BoundingBox(optics::PlaceDeformedVertices(target, paths, full, &scene, inst.viewer.eye, &stereo).mesh.V)};
}

void ExpectBoxNear(const json& box, const Eigen::AlignedBox3d& expected, const std::string& what) {
  ASSERT_TRUE(box.is_object()) << what << ": " << box.dump();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(box["min"][k].get<double>(), expected.min()[k], 1e-6) << what << " min " << k;
    EXPECT_NEAR(box["max"][k].get<double>(), expected.max()[k], 1e-6) << what << " max " << k;
  }
}

int CountFlag(const std::string& flags, char value) { return static_cast<int>(std::count(flags.begin(), flags.end(), value)); }

// sphere-mirror's knot moved 50 mm towards the viewer: part of it now lies in
// the realisable volume in front of the ball's focal surface, part still too
// deep (the whole knot is unrealisable where the example puts it).
TEST_F(StudioTest, StereoFlagsAndCountsAgreeWithSculptAndTheStereoBoxWithADirectComputation) {
  StartStudioOn(MakePiece(::testing::UnitTest::GetInstance()->current_test_info()->name(), "sphere-mirror"));
  const auto r = Post(Api("/preview"), R"({"placement": "stereo", "sculpture": {"translate": [95, -50, -60]}})");
  ASSERT_EQ(r->status, 200) << r->body;
  const json s = Json(r);
  EXPECT_EQ(s["state"]["placement"], "stereo");
  const json& stereo = s["stereo"];
  const int placed = stereo["placed"], unrealisable = stereo["unrealisable"];
  EXPECT_GT(placed, 0);
  EXPECT_GT(unrealisable, 0);
  EXPECT_GT(s["D"].get<int>(), 0) << "unserved vertices in view are disparity artifacts";
  EXPECT_EQ(stereo["colours"]["placed"], "#00aa00");  // side_view.png's
  EXPECT_EQ(stereo["colours"]["unrealisable"], "#c800c8");
  // Full stereo placement: the stereo box is the box.
  EXPECT_EQ(stereo["box"], s["box"]);

  const auto flags = client_->Get(Api("/stereo").c_str());
  ASSERT_EQ(flags->status, 200) << flags->body;
  ASSERT_EQ(static_cast<int>(flags->body.size()), s["total"].get<int>());
  EXPECT_EQ(CountFlag(flags->body, 1), placed);
  EXPECT_EQ(CountFlag(flags->body, 2), unrealisable);

  // sculpt of the saved piece counts the same.
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  const optics::Installation saved = optics::LoadInstallation(piece_ / "installation.json");
  ASSERT_EQ(saved.deformation.placement, optics::VertexPlacement::kStereo);
  optics::RunSculpt(piece_ / "installation.json", piece_ / "sculpt", {.width = 64, .height = 64, .quiet = true});
  const json sculpted = json::parse(ReadAll(piece_ / "sculpt" / "summary.json"));
  EXPECT_EQ(sculpted["stereo"]["placed"].get<int>(), placed);
  EXPECT_EQ(sculpted["stereo"]["unrealisable"].get<int>(), unrealisable);

  const DirectStereo direct = ComputeDirectly(saved);
  EXPECT_EQ(flags->body, direct.flags);
  ExpectBoxNear(stereo["box"], direct.box, "stereo placement");

  // With delta/mu the box is delta/mu's, the size for two eyes stays.
  const json d = Json(Post(Api("/preview"), R"({"placement": "delta"})"));
  EXPECT_EQ(d["D"].get<int>(), 0);
  EXPECT_NE(d["box"], d["stereo"]["box"]);
  ExpectBoxNear(d["stereo"]["box"], direct.box, "delta placement");
  EXPECT_EQ(d["stereo"]["flags_version"], stereo["flags_version"]) << "switching the placement traced both eyes again";
}

// examples/occluded's knot lies where the concave dome's real image can be:
// every vertex is realisable, so the size for two eyes is delta's own no more,
// and moving delta changes the box but not the size for two eyes.
TEST_F(StudioTest, InTheRealisableVolumeADeltaChangeLeavesTheStereoBox) {
  StartStudio();
  const json a = Json(Post(Api("/preview"), "{}"));
  EXPECT_EQ(a["state"]["placement"], "delta");
  EXPECT_EQ(a["stereo"]["unrealisable"].get<int>(), 0);
  EXPECT_EQ(a["stereo"]["placed"].get<int>(), a["mapped"].get<int>());
  const auto flags = client_->Get(Api("/stereo").c_str());
  ASSERT_EQ(flags->status, 200);
  EXPECT_EQ(CountFlag(flags->body, 1), a["total"].get<int>());

  const json b = Json(Post(Api("/preview"), R"({"delta": 1.2})"));
  EXPECT_NE(b["box"]["size_mm"], a["box"]["size_mm"]);
  EXPECT_EQ(b["stereo"]["box"], a["stereo"]["box"]);
  EXPECT_EQ(b["stereo"]["flags_version"], a["stereo"]["flags_version"]) << "a delta change traced both eyes again";
  ExpectBoxNear(b["stereo"]["box"], ComputeDirectly(optics::LoadInstallation(piece_ / "installation.json")).box, "occluded");

  // The eyes' distance moves them: traced again, and kept by Save with delta/mu.
  const json c = Json(Post(Api("/preview"), R"({"ipd_mm": 70})"));
  EXPECT_NE(c["stereo"]["flags_version"], b["stereo"]["flags_version"]);
  EXPECT_NE(c["stereo"]["box"], b["stereo"]["box"]);
  EXPECT_EQ(c["box"], b["box"]);
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  const optics::Installation saved = optics::LoadInstallation(piece_ / "installation.json");
  EXPECT_EQ(saved.deformation.placement, optics::VertexPlacement::kDelta);
  EXPECT_DOUBLE_EQ(saved.deformation.ipd_mm, 70);
  ExpectBoxNear(c["stereo"]["box"], ComputeDirectly(saved).box, "occluded, ipd 70");
}

TEST_F(StudioTest, StereoSettingsOutOfRangeAre400NamingTheField) {
  StartStudio();
  const auto r = Post(Api("/preview"), R"({"stereo_blend": 2})");
  ASSERT_EQ(r->status, 400);
  EXPECT_NE(Json(r)["error"].get<std::string>().find("deformation.stereo_blend = 2"), std::string::npos) << r->body;
  const auto p = Post(Api("/preview"), R"({"placement": "mono"})");
  ASSERT_EQ(p->status, 400);
  EXPECT_NE(Json(p)["error"].get<std::string>().find("request.placement = \"mono\""), std::string::npos) << p->body;
}

}  // namespace
}  // namespace anamorph::studio::testing
