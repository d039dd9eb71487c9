#pragma once
// Paths and files every test program uses. Outputs go under the build folder,
// so two checkouts testing at once never share a folder.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace anamorph::test_support {

// examples/NAME/installation.json in the source tree.
inline std::filesystem::path ExampleInstallation(const std::string& name) {
  return std::filesystem::path(ANAMORPH_SOURCE_DIR) / "examples" / name / "installation.json";
}

// BUILD/test_output/GROUP/NAME, removed: for a command that must create it.
inline std::filesystem::path AbsentOutputDir(const std::string& group, const std::string& name) {
  const auto dir = std::filesystem::path(ANAMORPH_BINARY_DIR) / "test_output" / group / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

// The same folder, created empty.
inline std::filesystem::path EmptyOutputDir(const std::string& group, const std::string& name) {
  const auto dir = AbsentOutputDir(group, name);
  std::filesystem::create_directories(dir);
  return dir;
}

inline nlohmann::json ReadJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  return nlohmann::json::parse(in);
}

// The whole file as text; "" when it cannot be read.
inline std::string ReadTextFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace anamorph::test_support
