#include "anamorph/mesh/staging_dir.h"

#include <unistd.h>

#include <atomic>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph {

namespace fs = std::filesystem;

StagingDir::StagingDir(const fs::path& destination) {
  if (destination.empty()) throw Error("output folder: empty path; pass --out DIR");
  destination_ = fs::absolute(destination).lexically_normal();
  if (destination_.filename().empty()) destination_ = destination_.parent_path();  // "out/"
  std::error_code ec;
  if (fs::exists(destination_, ec) && !fs::is_directory(destination_, ec))
    throw Error("output '" + destination.string() + "' exists and is not a folder; give a folder");
  for (fs::path p = destination_.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path())
    created_.insert(created_.begin(), p);
  for (const fs::path& p : created_)
    if (!fs::create_directory(p, ec) && ec) throw Error("cannot create output folder '" + p.string() + "': " + ec.message());
  // Unique per process and per object: two jobs of one process (the studio)
  // may stage outputs for the same folder at once.
  static std::atomic<int> counter{0};
  std::string name = ".";  // appended piecewise: GCC 12 warns (-Wrestrict) on "literal" + string temporaries
  name += destination_.filename().string();
  name += ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  staging_ = destination_.parent_path() / name;
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec))
    throw Error("cannot create a staging folder beside '" + destination.string() + "': " + ec.message());
}

StagingDir::~StagingDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (committed_) return;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);  // only if still empty
}

void StagingDir::Commit() {
  std::error_code ec;
  fs::create_directories(destination_, ec);
  if (ec) throw Error("cannot create output folder '" + destination_.string() + "': " + ec.message());
  for (const auto& entry : fs::directory_iterator(staging_)) {
    const fs::path target = destination_ / entry.path().filename();
    if (fs::is_directory(target, ec)) fs::remove_all(target, ec);
    fs::rename(entry.path(), target, ec);
    if (ec) throw Error("cannot move '" + entry.path().string() + "' to '" + target.string() + "': " + ec.message());
  }
  committed_ = true;
}

}  // namespace anamorph
