// `anamorph optimize` as a user meets it: the JSON summary, the flags, the
// exit code and message for bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "run_command.h"
#include "test_support.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

const std::string kExample = std::string(ANAMORPH_SOURCE_DIR) + "/examples/occluded/installation.json";

TEST(OptimizeCommand, PrintsTheSummaryAndWritesTheImprovedInstallation) {
  const fs::path out = test_support::AbsentOutputDir("optimize_command", "summary");
  const auto r = RunAnamorph("optimize " + kExample + " --out " + out.string() +
                             " --budget 16 --size 64 --seed 3 --threads 1 --quiet --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet printed: " << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_LE(summary["evaluations"].get<int>(), 16);
  EXPECT_EQ(summary["seed"].get<int>(), 3);
  EXPECT_EQ(summary["render"]["width"].get<int>(), 64);
  EXPECT_LE(summary["E_after"].get<double>(), summary["E_before"].get<double>());
  EXPECT_TRUE(fs::exists(out / "installation.json"));
  // The improved installation runs through `sculpt` as it is.
  const auto sculpt = RunAnamorph("sculpt " + (out / "installation.json").string() + " --out " + (out / "again").string() +
                                  " --width 64 --height 64 --quiet");
  EXPECT_EQ(sculpt.exit_code, 0) << sculpt.err;
  fs::remove_all(out);
}

TEST(OptimizeCommand, ProgressGoesToStderr) {
  const fs::path out = test_support::AbsentOutputDir("optimize_command", "progress");
  const auto r = RunAnamorph("optimize " + kExample + " --out " + out.string() + " --budget 6 --size 48");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("[optimize]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("iteration"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("E "), std::string::npos) << r.out;
  fs::remove_all(out);
}

TEST(OptimizeCommand, BadBudgetIsBadInput) {
  const auto r = RunAnamorph("optimize " + kExample + " --out /tmp/anamorph_never --budget 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("budget"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/tmp/anamorph_never"));
}

}  // namespace
}  // namespace anamorph::apps
