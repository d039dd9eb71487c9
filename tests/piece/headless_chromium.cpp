#include "headless_chromium.h"

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace anamorph::piece::testing {

BrowserResult LoadInChromium(const std::filesystem::path& html) {
  const std::filesystem::path log = html.parent_path() / "chromium.log";
  const std::filesystem::path profile = html.parent_path() / "chromium-profile";
  // No network: the page must be self-contained; a blocked request would show in the log.
  const std::string command = "/usr/bin/chromium --headless --no-sandbox --disable-gpu --no-first-run "
                              "--user-data-dir='" + profile.string() + "' --enable-logging=stderr --v=0 "
                              "--proxy-server='127.0.0.1:9' --virtual-time-budget=5000 --dump-dom 'file://" +
                              std::filesystem::absolute(html).string() + "' 2>'" + log.string() + "'";
  BrowserResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[65536];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.dom.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("CONSOLE") != std::string::npos || line.find("Uncaught") != std::string::npos) r.console += line + "\n";
  }
  return r;
}

}  // namespace anamorph::piece::testing
