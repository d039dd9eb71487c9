#pragma once
// All-or-nothing output folders: a command writes into a hidden staging
// folder beside the destination and commits it at the end; if anything
// throws before Commit(), the staging folder is removed and the destination
// is untouched. Every module writes its output folders through it.
#include <filesystem>

namespace anamorph {

class StagingDir {
 public:
  explicit StagingDir(const std::filesystem::path& destination);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  // Moves every staged file into the destination (replacing same-named files).
  void Commit();

 private:
  std::filesystem::path destination_, staging_;
  bool committed_ = false;
};

}  // namespace anamorph
