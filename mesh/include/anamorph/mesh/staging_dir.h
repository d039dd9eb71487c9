#pragma once
// All-or-nothing output folders: a command writes into a hidden staging
// folder beside the destination and commits it at the end; if anything
// throws before Commit(), the staging folder (and any folder created for it)
// is removed and the destination is untouched. Every module writes its
// output folders through it.
#include <filesystem>
#include <vector>

namespace anamorph {

class StagingDir {
 public:
  // Throws anamorph::Error for an empty path, a destination that is a file,
  // or a folder that cannot be created.
  explicit StagingDir(const std::filesystem::path& destination);
  ~StagingDir();  // removes the staging folder, and the folders it created unless committed
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  // Moves every entry of the staging folder into the destination, replacing
  // entries of the same name (a sub-folder as a whole, so no file of an
  // earlier run is left in it), and removes the staging folder.
  void Commit();

 private:
  std::filesystem::path destination_, staging_;
  std::vector<std::filesystem::path> created_;  // ancestors of the destination created here, outermost first
  bool committed_ = false;
};

}  // namespace anamorph
