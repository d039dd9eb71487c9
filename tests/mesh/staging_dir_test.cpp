#include "anamorph/mesh/staging_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "error_message.h"
#include "test_support.h"

namespace anamorph {
namespace {

namespace fs = std::filesystem;

class StagingDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::EmptyOutputDir("staging_dir", ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Nothing but `expected` entries in dir_: no staging folder left behind.
  void ExpectOnly(std::size_t expected) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      ++n;
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    }
    EXPECT_EQ(n, expected);
  }
  fs::path dir_;
};

TEST_F(StagingDirTest, CommitMovesEverythingIntoANewFolder) {
  const fs::path out = dir_ / "out";
  {
    StagingDir staging(out);
    EXPECT_FALSE(fs::exists(out)) << "nothing is visible before Commit";
    fs::create_directories(staging.path() / "sub");
    std::ofstream(staging.path() / "a.txt") << "a";
    std::ofstream(staging.path() / "sub" / "b.txt") << "b";
    staging.Commit();
  }
  EXPECT_EQ(test_support::ReadTextFile(out / "a.txt"), "a");
  EXPECT_EQ(test_support::ReadTextFile(out / "sub" / "b.txt"), "b");
  ExpectOnly(1);
}

TEST_F(StagingDirTest, AThrowBeforeCommitLeavesTheDestinationAsItWas) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "a.txt") << "old";
  EXPECT_THROW(
      {
        StagingDir staging(out);
        std::ofstream(staging.path() / "a.txt") << "new";
        throw Error("a step failed");
      },
      Error);
  EXPECT_EQ(test_support::ReadTextFile(out / "a.txt"), "old");
  ExpectOnly(1);
}

TEST_F(StagingDirTest, CommitIntoAnExistingFolderReplacesSameNamedFilesAndKeepsTheRest) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "a.txt") << "old";
  std::ofstream(out / "kept.txt") << "kept";
  StagingDir staging(out);
  std::ofstream(staging.path() / "a.txt") << "new";
  staging.Commit();
  EXPECT_EQ(test_support::ReadTextFile(out / "a.txt"), "new");
  EXPECT_EQ(test_support::ReadTextFile(out / "kept.txt"), "kept");
}

TEST_F(StagingDirTest, BadDestinationsAreErrorsThatNameThem) {
  EXPECT_NE(test_support::MessageOf([] { StagingDir staging(""); }).find("--out"), std::string::npos);
  const fs::path file = dir_ / "a file";
  std::ofstream(file) << "x";
  const std::string message = test_support::MessageOf([&] { StagingDir staging(file); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("not a folder"), std::string::npos) << message;
  ExpectOnly(1);
}

TEST_F(StagingDirTest, ASubFolderIsReplacedWholeSoNoEarlierFileStaysInIt) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "optics");
  std::ofstream(out / "optics" / "old_element.ply") << "old";
  StagingDir staging(out);
  fs::create_directories(staging.path() / "optics");
  std::ofstream(staging.path() / "optics" / "new_element.ply") << "new";
  staging.Commit();
  EXPECT_TRUE(fs::exists(out / "optics" / "new_element.ply"));
  EXPECT_FALSE(fs::exists(out / "optics" / "old_element.ply"));
}

TEST_F(StagingDirTest, FoldersCreatedForAFailedOutputAreRemovedAgain) {
  const fs::path out = dir_ / "a" / "b" / "out";
  {
    StagingDir staging(out);
    EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "a"));
  ExpectOnly(0);
}

TEST_F(StagingDirTest, TwoOutputsStagedAtOnceInOneProcessDoNotShareAFolder) {
  const fs::path out = dir_ / "out";
  StagingDir first(out), second(out);
  EXPECT_NE(first.path(), second.path());
  std::ofstream(first.path() / "a.txt") << "first";
  std::ofstream(second.path() / "b.txt") << "second";
  first.Commit();
  second.Commit();
  EXPECT_EQ(test_support::ReadTextFile(out / "a.txt"), "first");
  EXPECT_EQ(test_support::ReadTextFile(out / "b.txt"), "second");
}

}  // namespace
}  // namespace anamorph
