#pragma once
// `anamorph optimize` (paper §3.6, beyond its greedy search): lower the
// artifact energy E of an installation by searching delta and mu first
// (they keep the intended view), then every move the installation's
// "optimize" key allows, with a parallel pattern search and random kicks.
#include <filesystem>
#include <functional>
#include <string>

namespace anamorph::optics {

struct OptimizeOptions {
  int budget = 0;             // evaluations of E; 0 = the installation's (default 200)
  int seed = -1;              // -1 = the installation's (default 1)
  int width = 0, height = 0;  // evaluation and output render size; 0 = the installation's
  bool quiet = false;         // no progress on stderr
  // Called after every search iteration with a one-line JSON object
  // {"iteration", "phase", "evaluations", "budget", "E_best", "move"}, e.g. for a live progress bar.
  std::function<void(const std::string& progress_json)> progress;
  // Polled between iterations; returning true stops the search with
  // anamorph::Error("optimisation cancelled") and nothing written.
  std::function<bool()> cancelled;
  void Check() const;
};

struct OptimizeSummary {
  std::string json;  // the text of optimize.json
  double E_before = 0, E_after = 0;
  double E_zone_before = 0, E_zone_after = 0;  // optimize.zone: E averaged over its eyes (else equal to E)
  int evaluations = 0;
};

// Writes into out_dir: installation.json (the improved installation), the
// outputs of `sculpt` for it, optimize.json and optimize_plot.png (E against
// iterations). All or nothing: a failure leaves out_dir as it was.
OptimizeSummary RunOptimize(const std::filesystem::path& installation, const std::filesystem::path& out_dir,
                            const OptimizeOptions& options);

}  // namespace anamorph::optics
