#pragma once
// All-or-nothing output folders: files are written into a hidden sibling
// folder and moved into the destination by Commit(); if anything throws
// first, the staging folder is removed and the destination is untouched.
// (The same contract as optics' StagingDir; modules may not depend on each
// other, so deflect keeps its own.)
#include <filesystem>

namespace anamorph::deflect {

class Staging {
 public:
  explicit Staging(const std::filesystem::path& destination);
  ~Staging();
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  void Commit();  // moves every staged file (and sub-folder file) into the destination

 private:
  std::filesystem::path destination_, staging_;
  bool committed_ = false;
};

}  // namespace anamorph::deflect
