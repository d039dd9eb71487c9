#pragma once
// Loads a page in Debian's chromium, headless, and returns the DOM after its
// scripts ran and what the page logged to the console.
#include <filesystem>
#include <string>

namespace anamorph::piece::testing {

struct BrowserResult {
  int exit_code = -1;
  std::string dom;      // document after load
  std::string console;  // chromium's log lines of console messages and page errors
};

BrowserResult LoadInChromium(const std::filesystem::path& html);

}  // namespace anamorph::piece::testing
