// Every command lists itself in `anamorph --help` with one line and ends its
// own --help with an example, and takes the common flags.
#include <gtest/gtest.h>

#include <sstream>

#include "run_command.h"

namespace anamorph::apps {
namespace {

using testing::RunAnamorph;

TEST(Help, EveryCommandHasALineAndAnExample) {
  const auto top = RunAnamorph("--help");
  ASSERT_EQ(top.exit_code, 0);
  std::istringstream lines(top.out.substr(top.out.find("Subcommands:")));
  std::string line;
  std::getline(lines, line);
  int commands = 0;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name, summary;
    if (!(words >> name)) continue;
    std::getline(words, summary);
    ++commands;
    EXPECT_GT(summary.size(), 20u) << name << " has no one-line summary";
    const auto help = RunAnamorph(name + " --help");
    EXPECT_EQ(help.exit_code, 0) << name;
    EXPECT_NE(help.out.find("Example: anamorph " + name), std::string::npos) << name << ":\n" << help.out;
    if (name != "press") {  // press's flags belong to its sub-commands
      for (const char* flag : {"--quiet", "--json", "--threads"}) EXPECT_NE(help.out.find(flag), std::string::npos) << name << " " << flag;
    }
  }
  EXPECT_GE(commands, 10);
}

TEST(Help, AnUnknownCommandIsBadInput) {
  const auto r = RunAnamorph("sculptt");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(r.err.empty());
}

}  // namespace
}  // namespace anamorph::apps
