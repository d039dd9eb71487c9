#pragma once
// Runs the `anamorph` program as a user would and captures what it says.
#include <string>

namespace anamorph::apps::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// `arguments` is appended to the program path and run by /bin/sh.
CommandResult RunAnamorph(const std::string& arguments);

}  // namespace anamorph::apps::testing
