#pragma once
// Sub-commands register themselves here, one file each (cmd_*.cpp), so adding
// a command touches no shared file. Commands stay thin: parse flags, call a
// module function, print where the results are.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace anamorph::apps {

// Exit codes of every command (documented in the README).
enum ExitCode : int { kOk = 0, kBadInput = 1, kRuntimeFailure = 2, kSafetyStop = 3 };

// Flags every command accepts.
struct CommonFlags {
  bool quiet = false;  // no progress on stderr
  bool json = false;   // print the JSON summary on stdout
  int threads = 0;     // worker threads; 0 = all cores
};

// `configure` adds the command's options to `command` and sets its callback,
// which returns the exit code. Call from a static initialiser.
using CommandSetup = std::function<void(CLI::App& command, CommonFlags& flags, int& exit_code)>;
bool RegisterCommand(const std::string& name, const std::string& summary, CommandSetup setup);

// Adds --quiet, --json and --threads to a command.
void AddCommonFlags(CLI::App& command, CommonFlags& flags);

// Where a piece step's progress and warnings go: stderr unless --quiet.
std::function<void(const std::string&)> StepWarnings(const CommonFlags& flags);

}  // namespace anamorph::apps
