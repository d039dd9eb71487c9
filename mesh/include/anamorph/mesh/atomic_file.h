#pragma once
// Outputs are never written half: write to a temporary sibling, then rename.
#include <filesystem>
#include <functional>
#include <string>

namespace anamorph {

// Calls write(temporary_path), then renames the temporary file onto `path`.
// If write throws, the temporary file is removed and `path` is untouched.
void WriteAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

// Writes `text` to `path` atomically.
void WriteTextAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace anamorph
