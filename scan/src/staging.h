#pragma once
// Outputs of a command are written into a staging folder beside the output
// folder and moved in only when every step succeeded, so a failure leaves the
// output folder as it was (and creates nothing).
#include <filesystem>
#include <vector>

namespace anamorph::scan {

class StagingDir {
 public:
  explicit StagingDir(const std::filesystem::path& out_dir);
  ~StagingDir();  // removes the staging folder (and folders it created) unless committed
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::filesystem::path& path() const { return stage_; }
  // Moves every entry of the staging folder into the output folder
  // (replacing entries of the same name) and removes the staging folder.
  void Commit();

 private:
  std::filesystem::path out_, stage_;
  std::vector<std::filesystem::path> created_;  // ancestors of out_ created here, innermost last
  bool committed_ = false;
};

}  // namespace anamorph::scan
