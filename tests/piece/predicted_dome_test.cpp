// A piece not scanned yet: the dome predicted from press.json stands in for
// the mirror, follows press.json, is marked as predicted in every record,
// and gives way to the scan once it exists.
#include "anamorph/piece/predicted_dome.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/piece/status.h"
#include "anamorph/piece/fab_step.h"
#include "anamorph/piece/sculpt_step.h"
#include "anamorph/press/dome_mesh.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

bool Says(const std::vector<std::string>& lines, const std::string& what) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(what) != std::string::npos; });
}

// press.json with another target height, dated after the prediction.
void SetTargetHeight(const PieceLayout& piece, double height_mm) {
  nlohmann::json press = test_support::ReadJsonFile(piece.press_config());
  press["target_height_mm"] = height_mm;
  std::ofstream(piece.press_config()) << press.dump(2);
  fs::last_write_time(piece.press_config(), fs::last_write_time(piece.predicted_dome()) + std::chrono::seconds(1));
}

StepStatus StatusOf(const PieceLayout& piece, const std::string& step) {
  for (const StepStatus& s : PieceStatus(piece)) {
    if (s.step == step) return s;
  }
  ADD_FAILURE() << "no step " << step;
  return {};
}

TEST(PredictedDome, IsTheDomeOfPressJsonAndFollowsIt) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder("predicted_follows"));
  const std::optional<PredictedDome> dome = UpdatePredictedDome(piece);
  ASSERT_TRUE(dome);
  EXPECT_EQ(dome->mesh, piece.predicted_dome());
  EXPECT_DOUBLE_EQ(dome->height_mm, 120.0);  // press.json's target, after springback
  EXPECT_DOUBLE_EQ(dome->die_diameter_mm, 1000.0);
  EXPECT_NEAR(dome->radius_of_curvature_mm, (500.0 * 500.0 + 120.0 * 120.0) / (2 * 120.0), 1e-9);
  EXPECT_EQ(dome->Describe(), "predicted from press.json: a 120 mm dome on the 1000 mm die (R = 1101.7 mm)");
  // The same mesh as `anamorph press dome PIECE/press.json`.
  const mesh::TriMesh written = mesh::LoadMesh(piece.predicted_dome()), expected = press::MakeDomeMesh(500, 120);
  ASSERT_EQ(written.NumVertices(), expected.NumVertices());
  ASSERT_EQ(written.NumFaces(), expected.NumFaces());
  EXPECT_LT((written.V - expected.V).cwiseAbs().maxCoeff(), 1e-3);

  SetTargetHeight(piece, 80);
  const std::optional<PredictedDome> lower = UpdatePredictedDome(piece);
  ASSERT_TRUE(lower);
  EXPECT_DOUBLE_EQ(lower->height_mm, 80.0);
  EXPECT_NEAR(mesh::LoadMesh(piece.predicted_dome()).V.col(2).maxCoeff(), 80.0, 1e-3);
}

TEST(PredictedDome, GivesWayToTheScanAndNeedsPressJsonUntilThen) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder("predicted_sources"));
  // Scanned: nothing is predicted, the prediction is left alone.
  mesh::SaveMesh(piece.scanned_mirror(), press::MakeDomeMesh(500, 110));
  EXPECT_FALSE(UpdatePredictedDome(piece));
  EXPECT_TRUE(fs::exists(piece.predicted_dome()));
  EXPECT_FALSE(LoadPieceInstallation(piece).optics[0].predicted);

  // Neither scan nor press.json: the old prediction is removed, and the error names both files.
  fs::remove(piece.scanned_mirror());
  fs::remove(piece.press_config());
  EXPECT_FALSE(UpdatePredictedDome(piece));
  EXPECT_FALSE(fs::exists(piece.predicted_dome()));
  try {
    LoadPieceInstallation(piece);
    FAIL() << "loaded with neither a scan nor press.json";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\"scan/mirror.ply\": file"), std::string::npos) << what;
    EXPECT_NE(what.find("\"predicted_mesh\": \"press/predicted_dome.ply\""), std::string::npos) << what;
    EXPECT_NE(what.find("restore press.json"), std::string::npos) << what;
  }

  // A broken press.json is an error, not a silent old prediction.
  std::ofstream(piece.press_config()) << "{ \"target_height_mm\": ";
  EXPECT_THROW(UpdatePredictedDome(piece), Error);
}

TEST(PredictedDome, StepsOnItSaySoAndGoStaleWhenTheMirrorIsScanned) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder("predicted_steps"));
  optics::SculptOptions sculpt;
  sculpt.quiet = true;
  sculpt.width = sculpt.height = 96;
  std::vector<std::string> said;
  RunSculptStep(piece, sculpt, [&](const std::string& line) { said.push_back(line); });
  EXPECT_TRUE(Says(said, "optics[0] (dome) is predicted, not measured: scan/mirror.ply does not exist yet, so "
                         "press/predicted_dome.ply stands in for it"));

  const std::optional<StepRecord> record = ReadStepRecord(piece.sculpt());
  ASSERT_TRUE(record);
  ASSERT_EQ(record->inputs.size(), 2u);
  EXPECT_EQ(record->inputs[1].path, "press/predicted_dome.ply");
  EXPECT_EQ(record->inputs[1].stands_in_for, "scan/mirror.ply");
  EXPECT_TRUE(Says(record->warnings, "is predicted, not measured"));
  const nlohmann::json summary = test_support::ReadJsonFile(piece.sculpt() / "summary.json");
  EXPECT_EQ(summary["optics"][0]["predicted"], true);
  EXPECT_EQ(summary["optics"][0]["mesh"], fs::absolute(piece.predicted_dome()).lexically_normal().string());
  EXPECT_EQ(summary["optics"][0]["instead_of"], fs::absolute(piece.scanned_mirror()).lexically_normal().string());
  EXPECT_EQ(StatusOf(piece, "sculpt").state, StepState::kUpToDate);

  // The casting of a sculpture made for the prediction says so.
  fab::FabOptions fab;
  fab.hollow = false;
  fab.images = false;
  said.clear();
  RunFabStep(piece, fab, [&](const std::string& line) { said.push_back(line); });
  EXPECT_TRUE(Says(said, "press/predicted_dome.ply, which stood in for scan/mirror.ply"));
  EXPECT_TRUE(Says(ReadStepRecord(piece.fab())->warnings, "fits the prediction, not the real mirror"));

  // The scan arrives: sculpt (and fab on it) are stale; sculpt again traces the scan.
  mesh::SaveMesh(piece.scanned_mirror(), press::MakeDomeMesh(500, 110));
  const StepStatus stale = StatusOf(piece, "sculpt");
  EXPECT_EQ(stale.state, StepState::kStale);
  ASSERT_FALSE(stale.reasons.empty());
  EXPECT_EQ(stale.reasons[0], "scan/mirror.ply exists now; sculpt ran on press/predicted_dome.ply, which stood in for it");
  EXPECT_EQ(StatusOf(piece, "fab").state, StepState::kStale);
  said.clear();
  RunSculptStep(piece, sculpt, [&](const std::string& line) { said.push_back(line); });
  EXPECT_FALSE(Says(said, "predicted"));
  EXPECT_EQ(ReadStepRecord(piece.sculpt())->inputs[1].path, "scan/mirror.ply");
  EXPECT_EQ(ReadStepRecord(piece.sculpt())->inputs[1].stands_in_for, "");
  // The optional deflectometry measurement would replace the scan, which is no stand-in:
  EXPECT_EQ(ReadStepRecord(piece.sculpt())->inputs[1].superseded_by, "deflect/mirror.ply");
  EXPECT_EQ(test_support::ReadJsonFile(piece.sculpt() / "summary.json")["optics"][0]["predicted"], false);
  EXPECT_EQ(StatusOf(piece, "sculpt").state, StepState::kUpToDate);
  // ... so fab on the scan's sculpture does not warn of a prediction.
  said.clear();
  RunFabStep(piece, fab, [&](const std::string& line) { said.push_back(line); });
  EXPECT_FALSE(Says(said, "fits the prediction"));
  EXPECT_FALSE(Says(ReadStepRecord(piece.fab())->warnings, "fits the prediction"));
}

}  // namespace
}  // namespace anamorph::piece
