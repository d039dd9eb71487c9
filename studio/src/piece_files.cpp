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

std::string PieceName(const std::filesystem::path& folder) {
  std::filesystem::path clean = folder.lexically_normal();
  if (!clean.has_filename()) clean = clean.parent_path();  // "pieces/dome/"
  std::string name = clean.filename().string();
  if (name == "." || name.empty()) name = std::filesystem::absolute(folder).lexically_normal().parent_path().filename().string();
  CheckFileName(name);
  return name;
}

}  // namespace anamorph::studio
