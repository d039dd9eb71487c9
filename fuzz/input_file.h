#pragma once
// Harnesses for loaders that take a path: the input is written to a file in
// a folder of this process (removed at exit), with the extension the loader
// picks its format from.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace anamorph::fuzz {

inline const std::filesystem::path& FuzzFolder() {
  static const std::filesystem::path folder = [] {
    const auto p = std::filesystem::temp_directory_path() / ("anamorph_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  static const struct Cleanup {
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(folder, ignored);
    }
  } cleanup;
  return folder;
}

inline std::filesystem::path WriteInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = FuzzFolder() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                              static_cast<std::streamsize>(size));
  return p;
}

// For loaders that read a folder of several files: the input is split at the
// lines "####" into the files `names`, in order, in the folder FuzzFolder()/`folder`.
inline std::filesystem::path WriteSplitInput(const std::string& folder, const std::vector<std::string>& names,
                                             const std::uint8_t* data, std::size_t size) {
  std::filesystem::create_directories(FuzzFolder() / folder);
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (std::size_t part = 0; part < names.size(); ++part) {
    const std::size_t split = part + 1 < names.size() ? rest.find("\n####\n") : std::string_view::npos;
    const std::string_view bytes = rest.substr(0, split);
    WriteInput(folder + "/" + names[part], reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    rest = split == std::string_view::npos ? std::string_view() : rest.substr(split + 6);
  }
  return FuzzFolder() / folder;
}

}  // namespace anamorph::fuzz
