// The `anamorph` command: dispatches to the registered sub-commands and maps
// errors to the documented exit codes.
#include <iostream>
#include <map>
#include <memory>

#include <tbb/global_control.h>

#include "anamorph/mesh/error.h"
#include "command.h"

namespace anamorph::apps {
namespace {

struct Registered {
  std::string summary;
  CommandSetup setup;
};

std::map<std::string, Registered>& Registry() {
  static std::map<std::string, Registered> registry;
  return registry;
}

}  // namespace

bool RegisterCommand(const std::string& name, const std::string& summary, CommandSetup setup) {
  Registry()[name] = Registered{summary, std::move(setup)};
  return true;
}

void AddCommonFlags(CLI::App& command, CommonFlags& flags) {
  command.add_flag("-q,--quiet", flags.quiet, "No progress output on stderr");
  command.add_flag("--json", flags.json, "Print the JSON summary on stdout");
  command.add_option("--threads", flags.threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->each([](const std::string& value) {
        // Every parallel loop of every module runs on TBB: one limit covers them all.
        static std::unique_ptr<tbb::global_control> limit;
        const int threads = std::stoi(value);
        limit = threads > 0 ? std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                                    static_cast<size_t>(threads))
                            : nullptr;
      });
}

std::function<void(const std::string&)> StepWarnings(const CommonFlags& flags) {
  if (flags.quiet) return {};
  return [](const std::string& line) { std::cerr << line << "\n"; };
}

}  // namespace anamorph::apps

int main(int argc, char** argv) {
  using namespace anamorph::apps;
  CLI::App app{"anamorph: fabrication suite for anamorphic sculptures seen through mirrors and lenses.\n"
               "Exit codes: 0 ok, 1 bad input, 2 runtime failure, 3 safety stop (press)."};
  app.require_subcommand(1);
  CommonFlags flags;
  int exit_code = kOk;
  for (auto& [name, entry] : Registry()) {
    CLI::App* command = app.add_subcommand(name, entry.summary);
    entry.setup(*command, flags, exit_code);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kBadInput;
  } catch (const anamorph::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "failure: " << e.what() << "\n";
    return kRuntimeFailure;
  }
  return exit_code;
}
