#include "anamorph/deflect/staging.h"

#include <unistd.h>

#include "anamorph/mesh/error.h"

namespace anamorph::deflect {
namespace fs = std::filesystem;

Staging::Staging(const fs::path& destination) : destination_(destination) {
  if (destination.empty()) throw Error("output folder: empty path; pass --out DIR");
  const fs::path parent = fs::absolute(destination).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create the output folder's parent: " + ec.message());
  staging_ = parent / ("." + fs::absolute(destination).filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw Error(staging_.string() + ": cannot create the staging folder: " + ec.message());
}

Staging::~Staging() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
}

void Staging::Commit() {
  fs::create_directories(destination_);
  for (auto it = fs::recursive_directory_iterator(staging_); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path target = destination_ / fs::relative(it->path(), staging_);
    if (it->is_directory()) {
      fs::create_directories(target);
    } else {
      fs::rename(it->path(), target);
    }
  }
  std::error_code ec;
  fs::remove_all(staging_, ec);
  committed_ = true;
}

}  // namespace anamorph::deflect
