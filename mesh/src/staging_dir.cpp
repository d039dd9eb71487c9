#include "anamorph/mesh/staging_dir.h"

#include <unistd.h>

#include "anamorph/mesh/error.h"

namespace anamorph {

namespace fs = std::filesystem;

StagingDir::StagingDir(const fs::path& destination) {
  if (destination.empty()) throw Error("output folder: empty path; pass --out DIR");
  destination_ = fs::absolute(destination);
  const fs::path parent = destination_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error("cannot create output folder '" + parent.string() + "': " + ec.message());
  staging_ = parent / ("." + destination_.filename().string() + ".staging-" + std::to_string(getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw Error("cannot write into '" + parent.string() + "': " + ec.message());
}

StagingDir::~StagingDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagingDir::Commit() {
  std::error_code ec;
  if (!fs::exists(destination_)) {
    fs::rename(staging_, destination_, ec);
    if (!ec) {
      committed_ = true;
      return;
    }
  }
  if (!fs::is_directory(destination_)) throw Error("output '" + destination_.string() + "' exists and is not a folder");
  for (const auto& entry : fs::recursive_directory_iterator(staging_)) {
    const fs::path target = destination_ / fs::relative(entry.path(), staging_);
    if (entry.is_directory()) {
      fs::create_directories(target);
    } else {
      fs::rename(entry.path(), target, ec);
      if (ec) throw Error("cannot move '" + target.string() + "' into place: " + ec.message());
    }
  }
  committed_ = true;
}

}  // namespace anamorph
