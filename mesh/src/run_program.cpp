#include "anamorph/mesh/run_program.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <fstream>

#include "anamorph/mesh/error.h"

extern char** environ;

namespace anamorph {
namespace {

// Our environment with `extra` added; an entry of the same name is replaced.
std::vector<std::string> MergedEnvironment(const std::vector<std::string>& extra) {
  std::vector<std::string> merged;
  auto name_of = [](const std::string& entry) { return entry.substr(0, entry.find('=')); };
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    bool replaced = false;
    for (const std::string& x : extra) replaced = replaced || name_of(x) == name_of(entry);
    if (!replaced) merged.push_back(entry);
  }
  merged.insert(merged.end(), extra.begin(), extra.end());
  return merged;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// posix_spawn's file actions, released on every path out.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

}  // namespace

int RunProgram(const std::vector<std::string>& argv, const RunProgramOptions& options) {
  if (argv.empty()) throw Error("RunProgram: no program given");
  const std::string& program = argv[0];
  FileActions actions;
  if (!options.working_dir.empty())
    posix_spawn_file_actions_addchdir_np(actions.get(), options.working_dir.c_str());
  int log_fd = -1;
  if (!options.log.empty()) {
    // Opened here rather than in the child, so that a log we cannot write is
    // reported as such and not as the program failing.
    log_fd = ::open(options.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0)
      throw Error("cannot write the log of '" + program + "' to " + options.log.string() + ": " + std::strerror(errno));
    posix_spawn_file_actions_adddup2(actions.get(), log_fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(actions.get(), log_fd, STDERR_FILENO);
  }
  std::vector<std::string> args = argv, env = MergedEnvironment(options.environment);
  pid_t pid = 0;
  const int rc =
      posix_spawnp(&pid, program.c_str(), actions.get(), nullptr, Pointers(args).data(), Pointers(env).data());
  if (log_fd >= 0) ::close(log_fd);
  if (rc != 0) throw Error("cannot start '" + program + "': " + std::strerror(rc) + " (is it installed and on PATH?)");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string LastLines(const std::filesystem::path& path, int count) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > count) lines.pop_front();
  }
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

}  // namespace anamorph
