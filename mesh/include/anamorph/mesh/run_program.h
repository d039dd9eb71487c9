#pragma once
// Runs an external program (COLMAP, POV-Ray) directly, without a shell, so
// that no path or argument needs quoting: a folder named "Jo's piece" works.
#include <filesystem>
#include <string>
#include <vector>

namespace anamorph {

struct RunProgramOptions {
  std::filesystem::path working_dir;  // where the program runs (empty: the current folder)
  std::filesystem::path log;          // its stdout and stderr, truncated first (empty: inherited)
  std::vector<std::string> environment;  // "NAME=value" entries added to (or replacing in) ours
};

// Starts `argv` (argv[0] is the program, looked up on PATH when it has no
// '/') and waits for it. Returns its exit status; a program ended by signal
// s returns 128 + s, as a shell would report it. Throws anamorph::Error,
// naming the program, when it cannot be started (not installed, not
// executable), and when the log cannot be opened.
int RunProgram(const std::vector<std::string>& argv, const RunProgramOptions& options = {});

// The last `count` lines of a text file (a failed program's log), for an
// error message; empty when the file cannot be read.
std::string LastLines(const std::filesystem::path& path, int count);

}  // namespace anamorph
