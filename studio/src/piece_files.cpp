#include "anamorph/studio/piece_files.h"

#include <algorithm>

#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

bool AllowedChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
}

}  // namespace

void CheckFileName(const std::string& name) {
  if (name.empty() || name.size() > 100)
    throw RequestError(400, "file name '" + name + "': must have 1 to 100 characters");
  if (!std::all_of(name.begin(), name.end(), AllowedChar))
    throw RequestError(400, "file name '" + name + "': use only letters, digits, '.', '_' and '-' (no folders)");
  if (name.front() == '.') throw RequestError(400, "file name '" + name + "': must not start with '.'");
}

std::filesystem::path ResolveInside(const std::filesystem::path& root, const std::string& relative) {
  if (relative.empty()) throw RequestError(400, "empty file path");
  if (relative.front() == '/') throw RequestError(400, "file path '" + relative + "': must be relative (no leading '/')");
  std::filesystem::path path = root;
  size_t start = 0;
  while (start <= relative.size()) {
    const size_t end = std::min(relative.find('/', start), relative.size());
    const std::string part = relative.substr(start, end - start);
    if (part == "..") throw RequestError(400, "file path '" + relative + "': '..' would leave the folder");
    CheckFileName(part);
    path /= part;
    start = end + 1;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw RequestError(404, "no file '" + relative + "' here");
  // A symbolic link inside the folder must not lead out of it.
  const std::filesystem::path real = std::filesystem::canonical(path, ec);
  const std::filesystem::path real_root = std::filesystem::canonical(root, ec);
  const auto [r, p] = std::mismatch(real_root.begin(), real_root.end(), real.begin(), real.end());
  if (ec || r != real_root.end()) throw RequestError(400, "file path '" + relative + "': leads out of the folder");
  return path;
}

std::string PieceName(const std::filesystem::path& folder) {
  std::filesystem::path clean = folder.lexically_normal();
  if (!clean.has_filename()) clean = clean.parent_path();  // "pieces/dome/"
  std::string name = clean.filename().string();
  if (name == "." || name.empty()) name = std::filesystem::absolute(folder).lexically_normal().parent_path().filename().string();
  CheckFileName(name);
  return name;
}

}  // namespace anamorph::studio
