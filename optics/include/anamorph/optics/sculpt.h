#pragma once
// `anamorph sculpt`: deform the target of an installation, verify it by
// rendering, and write the results for other programs to take over.
#include <filesystem>
#include <string>

namespace anamorph::optics {

struct SculptOptions {
  int width = 0, height = 0;  // verification render size; 0 = the installation's (default 512)
  bool quiet = false;         // no progress on stderr
  void Check() const;
};

struct SculptSummary {
  std::string json;  // the text of summary.json
  double agreement = 0, error_px_median = 0, error_px_p95 = 0, error_px_max = 0;
  int mapped = 0, unmapped = 0;
};

// Writes into out_dir: sculpture.ply, target.ply, optics/<name>.ply,
// summary.json, view_intended.png, view_physical.png, error.png. Everything
// is first written to a staging folder, so a failure leaves out_dir as it was.
SculptSummary RunSculpt(const std::filesystem::path& installation, const std::filesystem::path& out_dir,
                        const SculptOptions& options);

}  // namespace anamorph::optics
