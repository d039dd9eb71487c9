#include "anamorph/mesh/atomic_file.h"

#include <fstream>
#include <system_error>
#include <unistd.h>

#include "anamorph/mesh/error.h"

namespace anamorph {

void WriteAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  if (path.has_parent_path() && !fs::is_directory(path.parent_path())) {
    throw Error("cannot write '" + path.string() + "': folder '" + path.parent_path().string() +
                "' does not exist");
  }
  // Keep the real extension last: some writers pick the format from it.
  fs::path temporary = path;
  temporary.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(getpid()) +
                             path.extension().string());
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw Error("cannot write '" + path.string() + "': rename failed (" + ec.message() + ")");
  }
}

void WriteTextAtomically(const std::filesystem::path& path, const std::string& text) {
  WriteAtomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error("cannot write '" + path.string() + "': disk full or not writable");
  });
}

}  // namespace anamorph
