#include "anamorph/mesh/run_program.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "error_message.h"
#include "test_support.h"

namespace anamorph {
namespace {

namespace fs = std::filesystem;

class RunProgramTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A quote and a space in the folder's name: what a shell command line would break on.
    dir_ = test_support::EmptyOutputDir("run_program", "Jo's piece " +
                                            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RunProgramTest, ExitStatusAndBothStreamsReachTheLog) {
  const fs::path log = dir_ / "log.txt";
  EXPECT_EQ(RunProgram({"sh", "-c", "echo to-out; echo to-err >&2; exit 3"}, {{}, log, {}}), 3);
  EXPECT_EQ(test_support::ReadTextFile(log), "to-out\nto-err\n");
}

TEST_F(RunProgramTest, ArgumentsArePassedVerbatimAndTheFolderIsTheWorkingDir) {
  const fs::path log = dir_ / "log.txt";
  const std::string tricky = "a 'b' \"c\" $HOME `x` ; > y";
  EXPECT_EQ(RunProgram({"sh", "-c", "printf '%s|' \"$1\" \"$(pwd)\"", "sh", tricky}, {dir_, log, {}}), 0);
  EXPECT_EQ(test_support::ReadTextFile(log), tricky + "|" + fs::canonical(dir_).string() + "|");
  EXPECT_FALSE(fs::exists(dir_ / "y")) << "an argument was interpreted by a shell";
}

TEST_F(RunProgramTest, AddedEnvironmentReplacesOursAndKeepsTheRest) {
  const fs::path log = dir_ / "log.txt";
  ::setenv("ANAMORPH_RUN_PROGRAM_TEST", "ours", 1);
  EXPECT_EQ(RunProgram({"sh", "-c", "printf '%s %s' \"$ANAMORPH_RUN_PROGRAM_TEST\" \"$ANAMORPH_ADDED\""},
                       {{}, log, {"ANAMORPH_RUN_PROGRAM_TEST=theirs", "ANAMORPH_ADDED=1"}}),
            0);
  EXPECT_EQ(test_support::ReadTextFile(log), "theirs 1");
  EXPECT_EQ(RunProgram({"sh", "-c", "test -n \"$PATH\""}), 0) << "the rest of the environment is kept";
}

TEST_F(RunProgramTest, ASignalIsReportedAsAShellWould) {
  EXPECT_EQ(RunProgram({"sh", "-c", "kill -9 $$"}), 128 + 9);
}

TEST_F(RunProgramTest, AMissingProgramIsAnErrorNamingIt) {
  const std::string message =
      test_support::MessageOf([] { RunProgram({"anamorph-no-such-program", "x"}); });
  EXPECT_NE(message.find("cannot start 'anamorph-no-such-program'"), std::string::npos) << message;
  EXPECT_NE(message.find("installed"), std::string::npos) << message;
}

TEST_F(RunProgramTest, AnUnwritableLogIsAnErrorNamingIt) {
  const fs::path log = dir_ / "missing folder" / "log.txt";
  const std::string message = test_support::MessageOf([&] { RunProgram({"true"}, {{}, log, {}}); });
  EXPECT_NE(message.find(log.string()), std::string::npos) << message;
}

TEST_F(RunProgramTest, LastLinesKeepsTheEndOfALog) {
  const fs::path log = dir_ / "log.txt";
  std::ofstream(log) << "1\n2\n3\n4\n";
  EXPECT_EQ(LastLines(log, 2), "3\n4\n");
  EXPECT_EQ(LastLines(log, 10), "1\n2\n3\n4\n");
  EXPECT_EQ(LastLines(dir_ / "absent.txt", 2), "");
}

}  // namespace
}  // namespace anamorph
