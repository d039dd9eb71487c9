#include "run_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace anamorph::apps::testing {

CommandResult RunAnamorph(const std::string& arguments) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(getpid());
  const auto out_path = dir / ("anamorph_cmd_" + tag + ".out"), err_path = dir / ("anamorph_cmd_" + tag + ".err");
  const std::string command = std::string(ANAMORPH_PROGRAM) + " " + arguments + " > " + out_path.string() + " 2> " +
                              err_path.string() + " < /dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

}  // namespace anamorph::apps::testing
