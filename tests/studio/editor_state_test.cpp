// The editor state: partial merges, refusals with a message, and the
// installation it gives.
#include <gtest/gtest.h>

#include <tuple>

#include "anamorph/optics/installation.h"
#include "anamorph/studio/editor_state.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

optics::Installation Occluded() {
  return optics::LoadInstallation(std::filesystem::path(ANAMORPH_SOURCE_DIR) / "examples/occluded/installation.json");
}

int StatusOf(const EditorState& s, const std::string& body, std::string* message = nullptr) {
  try {
    MergeEditorState(s, body);
  } catch (const RequestError& e) {
    if (message) *message = e.what();
    return e.status();
  }
  return 200;
}

TEST(EditorState, ReadsTheInstallationValues) {
  const EditorState s = EditorStateFromInstallation(Occluded());
  ASSERT_TRUE(s.delta.has_value());
  EXPECT_DOUBLE_EQ(*s.delta, 0.6);
  EXPECT_DOUBLE_EQ(s.mu, 1.0);
  EXPECT_EQ(s.eye, Eigen::Vector3d(0, -2500, 150));
  EXPECT_EQ(s.sculpture.translate, Eigen::Vector3d(60, 350, -40));
  EXPECT_EQ(s.sculpture.rotate_deg, Eigen::Vector3d(90, 0, 0));
  ASSERT_EQ(s.optics.size(), 1u);
  EXPECT_EQ(s.optics[0].rotate_deg, Eigen::Vector3d(-90, 0, 0));
}

TEST(EditorState, MergeChangesOnlyTheKeysGiven) {
  const EditorState s = EditorStateFromInstallation(Occluded());
  const EditorState m = MergeEditorState(s, R"({"delta": 1.25, "sculpture": {"translate": [1, 2, 3]}, "optics": [null]})");
  EXPECT_DOUBLE_EQ(*m.delta, 1.25);
  EXPECT_EQ(m.sculpture.translate, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(m.sculpture.rotate_deg, s.sculpture.rotate_deg);
  EXPECT_EQ(m.mu, s.mu);
  EXPECT_EQ(m.optics, s.optics);
  EXPECT_FALSE(MergeEditorState(s, R"({"delta": "auto"})").delta.has_value());
  EXPECT_EQ(MergeEditorState(s, R"({"optics": [{"translate": [0, 5, 0]}]})").optics[0].translate, Eigen::Vector3d(0, 5, 0));
  const EditorState stereo = MergeEditorState(s, R"({"placement": "stereo", "stereo_blend": 0.5})");
  EXPECT_EQ(stereo.placement, optics::VertexPlacement::kStereo);
  EXPECT_DOUBLE_EQ(stereo.stereo_blend, 0.5);
  EXPECT_DOUBLE_EQ(stereo.ipd_mm, 64);
  EXPECT_EQ(MergeEditorState(stereo, R"({"placement": "delta"})").placement, optics::VertexPlacement::kDelta);
}

TEST(EditorState, RefusesMalformedRequestsWithAMessage) {
  const EditorState s = EditorStateFromInstallation(Occluded());
  std::string why;
  EXPECT_EQ(StatusOf(s, "{delta: 1", &why), 400);
  EXPECT_NE(why.find("not valid JSON"), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, R"({"delat": 1})", &why), 400);
  EXPECT_NE(why.find("request: unknown key \"delat\""), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, R"({"mu": "big"})", &why), 400);
  EXPECT_NE(why.find("request.mu = \"big\": must be a number"), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, R"({"viewer": {"eye": [1, 2]}})", &why), 400);
  EXPECT_NE(why.find("viewer.eye"), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, R"({"optics": [null, null]})", &why), 400);
  EXPECT_NE(why.find("an array of 1 placements"), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, "[1, 2]", &why), 400);
  EXPECT_EQ(StatusOf(s, R"({"delta": 1e999})", &why), 400);  // parses as infinity
  EXPECT_EQ(StatusOf(s, R"({"placement": "both"})", &why), 400);
  EXPECT_NE(why.find("request.placement = \"both\": must be \"delta\""), std::string::npos) << why;
  EXPECT_EQ(StatusOf(s, R"({"ipd_mm": "wide"})", &why), 400);
  EXPECT_NE(why.find("request.ipd_mm = \"wide\": must be a number"), std::string::npos) << why;
}

TEST(EditorState, ApplyChecksTheResult) {
  const optics::Installation base = Occluded();
  EditorState s = EditorStateFromInstallation(base);
  s.delta = 0.9;
  s.eye = {10, -2000, 0};
  const optics::Installation inst = ApplyEditorState(base, s);
  EXPECT_DOUBLE_EQ(*inst.deformation.delta, 0.9);
  EXPECT_EQ(inst.viewer.eye, Eigen::Vector3d(10, -2000, 0));
  EXPECT_EQ(EditorStateFromInstallation(inst), s);
  s.delta = -1;
  EXPECT_THROW(ApplyEditorState(base, s), Error);
  s.delta = 1;
  s.look_at = s.eye;
  EXPECT_THROW(ApplyEditorState(base, s), Error);
  // Ranges are the installation's, named as in its file.
  s.look_at = base.viewer.look_at;
  s.placement = optics::VertexPlacement::kStereo;
  s.ipd_mm = 70;
  s.stereo_blend = 0.25;
  const optics::Installation stereo = ApplyEditorState(base, s);
  EXPECT_EQ(stereo.deformation.placement, optics::VertexPlacement::kStereo);
  EXPECT_DOUBLE_EQ(stereo.deformation.ipd_mm, 70);
  EXPECT_DOUBLE_EQ(stereo.deformation.stereo_blend, 0.25);
  EXPECT_EQ(EditorStateFromInstallation(stereo), s);
  for (const auto& [ipd, blend, field] : {std::tuple{0.0, 1.0, "deformation.ipd_mm = 0"}, std::tuple{64.0, 1.5, "deformation.stereo_blend = 1.5"}}) {
    s.ipd_mm = ipd;
    s.stereo_blend = blend;
    try {
      ApplyEditorState(base, s);
      ADD_FAILURE() << field << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

TEST(EditorState, JsonRoundTrip) {
  EditorState s = EditorStateFromInstallation(Occluded());
  s.mu = 0.75;
  s.placement = optics::VertexPlacement::kStereo;
  s.ipd_mm = 58;
  s.stereo_blend = 0.5;
  s.optics[0].translate = {1, -2, 3};
  EXPECT_EQ(MergeEditorState(EditorStateFromInstallation(Occluded()), EditorStateToJson(s)), s);
}

}  // namespace
}  // namespace anamorph::studio
