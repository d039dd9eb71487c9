// Step records and staleness: touching the mirror scan marks the sculpture
// and fab steps stale; running them again makes them current.
#include "anamorph/piece/status.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/piece/fab_step.h"
#include "anamorph/piece/sculpt_step.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

StepStatus Of(const PieceLayout& piece, const std::string& step) {
  for (const StepStatus& s : PieceStatus(piece)) {
    if (s.step == step) return s;
  }
  ADD_FAILURE() << "no step " << step;
  return {};
}

fab::FabOptions QuickFab() {
  fab::FabOptions o;
  o.hollow = false;  // the records are under test, not the shell
  o.images = false;
  return o;
}

TEST(PieceStatus, TouchingTheMirrorScanMakesSculptAndFabStale) {
  const PieceLayout piece = testing::PieceWithDomeMirror("stale");
  EXPECT_EQ(Of(piece, "sculpt").state, StepState::kNotRun);
  optics::SculptOptions sculpt;
  sculpt.quiet = true;
  sculpt.width = sculpt.height = 96;
  RunSculptStep(piece, sculpt);
  RunFabStep(piece, QuickFab());
  EXPECT_EQ(Of(piece, "sculpt").state, StepState::kUpToDate);
  EXPECT_EQ(Of(piece, "fab").state, StepState::kUpToDate);
  EXPECT_EQ(Of(piece, "press").state, StepState::kNotRun);
  const std::optional<StepRecord> record = ReadStepRecord(piece.sculpt());
  ASSERT_TRUE(record);
  ASSERT_EQ(record->inputs.size(), 2u);  // installation.json and the mirror it names
  EXPECT_EQ(record->inputs[1].path, "scan/mirror.ply");
  EXPECT_EQ(record->inputs[1].sha256.size(), 64u);

  // touch scan/mirror.ply
  fs::last_write_time(piece.scan() / "mirror.ply", fs::file_time_type::clock::now() + std::chrono::seconds(2));
  const StepStatus sculpt_status = Of(piece, "sculpt"), fab_status = Of(piece, "fab");
  EXPECT_EQ(sculpt_status.state, StepState::kStale);
  ASSERT_FALSE(sculpt_status.reasons.empty());
  EXPECT_NE(sculpt_status.reasons[0].find("scan/mirror.ply"), std::string::npos) << sculpt_status.reasons[0];
  EXPECT_EQ(fab_status.state, StepState::kStale);
  ASSERT_FALSE(fab_status.reasons.empty());
  EXPECT_NE(fab_status.reasons[0].find("sculpt"), std::string::npos) << fab_status.reasons[0];

  // A step that builds on a stale one says so before it runs.
  std::vector<std::string> said;
  RunFabStep(piece, QuickFab(), [&](const std::string& line) { said.push_back(line); });
  EXPECT_TRUE(std::any_of(said.begin(), said.end(), [](const std::string& l) { return l.find("sculpt is stale") != std::string::npos; }));

  RunSculptStep(piece, sculpt);
  RunFabStep(piece, QuickFab());
  EXPECT_EQ(Of(piece, "sculpt").state, StepState::kUpToDate);
  EXPECT_EQ(Of(piece, "fab").state, StepState::kUpToDate);
}

TEST(PieceStatus, AnEditedInstallationIsAChangeOfContent) {
  const PieceLayout piece = testing::PieceWithDomeMirror("edited");
  optics::SculptOptions sculpt;
  sculpt.quiet = true;
  sculpt.width = sculpt.height = 64;
  RunSculptStep(piece, sculpt);
  std::ofstream(piece.installation(), std::ios::app) << "\n// moved the viewer\n";
  const StepStatus s = Of(piece, "sculpt");
  EXPECT_EQ(s.state, StepState::kStale);
  ASSERT_FALSE(s.reasons.empty());
  EXPECT_NE(s.reasons[0].find("installation.json changed"), std::string::npos) << s.reasons[0];
}

TEST(PieceStatus, ADamagedRecordIsReportedWithTheFix) {
  const PieceLayout piece = testing::PieceWithDomeMirror("damaged");
  std::ofstream(piece.sculpt() / "step.json") << "{ not json";
  try {
    PieceStatus(piece);
    FAIL() << "a damaged step.json was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run the step again"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::piece
