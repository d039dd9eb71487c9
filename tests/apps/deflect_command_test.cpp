// `anamorph deflect PIECE`: the deflect step on a piece folder, through the
// real program. A piece not yet scanned, or without a rig, is refused with
// what to do, and nothing is written.
#include <gtest/gtest.h>

#include <filesystem>

#include "run_command.h"
#include "test_support.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

TEST(DeflectCommand, APieceWithoutAScanOrARigIsRefusedSayingWhatToDo) {
  const fs::path piece = test_support::AbsentOutputDir("apps", "deflect_piece");
  ASSERT_EQ(RunAnamorph("new " + piece.string()).exit_code, 0);

  const auto unscanned = RunAnamorph("deflect " + piece.string());
  EXPECT_EQ(unscanned.exit_code, 1);
  EXPECT_NE(unscanned.err.find("scan/mirror.ply does not exist"), std::string::npos) << unscanned.err;
  EXPECT_NE(unscanned.err.find("anamorph scan"), std::string::npos) << unscanned.err;

  ASSERT_EQ(RunAnamorph("deflect dome --out " + (piece / "scan" / "mirror.ply").string()).exit_code, 0);
  const auto no_rig = RunAnamorph("deflect " + piece.string());
  EXPECT_EQ(no_rig.exit_code, 1);
  EXPECT_NE(no_rig.err.find("rig/rig.json does not exist"), std::string::npos) << no_rig.err;
  EXPECT_NE(no_rig.err.find("anamorph deflect simulate"), std::string::npos) << no_rig.err;
  const auto with_out = RunAnamorph("deflect " + piece.string() + " --out " + (piece / "elsewhere").string());
  EXPECT_EQ(with_out.exit_code, 1);
  EXPECT_NE(with_out.err.find("is a piece folder"), std::string::npos) << with_out.err;
  EXPECT_FALSE(fs::exists(piece / "elsewhere"));
  EXPECT_FALSE(fs::exists(piece / "deflect" / "mirror.ply"));
  EXPECT_FALSE(fs::exists(piece / "deflect" / "step.json"));
}

}  // namespace
}  // namespace anamorph::apps
