#pragma once
// Harnesses for loaders that take a path: the input is written to a file in
// a folder of this process (removed at exit), with the extension the loader
// picks its format from.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace anamorph::fuzz
