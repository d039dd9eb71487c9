#include "staging.h"

#include <unistd.h>

#include <atomic>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {
namespace fs = std::filesystem;

StagingDir::StagingDir(const fs::path& out_dir) : out_(fs::absolute(out_dir).lexically_normal()) {
  if (out_.filename().empty()) out_ = out_.parent_path();
  std::error_code ec;
  if (fs::exists(out_, ec) && !fs::is_directory(out_, ec))
    throw Error("output folder '" + out_dir.string() + "' is an existing file; give a folder");
  for (fs::path p = out_.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) created_.insert(created_.begin(), p);
  for (const auto& p : created_)
    if (!fs::create_directory(p, ec) && ec)
      throw Error("cannot create output folder '" + p.string() + "': " + ec.message());
  static std::atomic<int> counter{0};
  std::string name = ".";  // appended piecewise: GCC 12 warns (-Wrestrict) on "literal" + string temporaries
  name += out_.filename().string();
  name += ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  stage_ = out_.parent_path() / name;
  fs::remove_all(stage_, ec);
  if (!fs::create_directory(stage_, ec))
    throw Error("cannot create a staging folder beside '" + out_dir.string() + "': " + ec.message());
}

StagingDir::~StagingDir() {
  std::error_code ec;
  fs::remove_all(stage_, ec);
  if (committed_) return;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);  // only if still empty
}

void StagingDir::Commit() {
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec) throw Error("cannot create output folder '" + out_.string() + "': " + ec.message());
  for (const auto& entry : fs::directory_iterator(stage_)) {
    const fs::path target = out_ / entry.path().filename();
    if (fs::is_directory(target, ec)) fs::remove_all(target, ec);
    fs::rename(entry.path(), target, ec);
    if (ec) throw Error("cannot move '" + entry.path().string() + "' to '" + target.string() + "': " + ec.message());
  }
  committed_ = true;
}

}  // namespace anamorph::scan
