#include "anamorph/optics/optimize.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/staging_dir.h"
#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/installation_moves.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/optimize_defaults.h"
#include "anamorph/optics/pattern_search.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/view_images.h"
#include "json_util.h"

namespace anamorph::optics {
namespace {

using nlohmann::json;

// Infeasible candidates rank above every feasible one, nearer ones first,
// so the search can walk back into the feasible set.
constexpr double kInfeasible = 1e12;

json EvaluationJson(const Evaluation& e) {
  json j = {{"R", e.R}, {"O", e.O}, {"P", e.P}, {"D", e.D}, {"E", e.E}, {"mapped", e.mapped},
            {"bbox_mm", {{"min", ToJson(e.box.min())}, {"max", ToJson(e.box.max())}, {"size", ToJson(e.box.sizes())}}}};
  if (e.zone_eyes > 0) j["E_zone"] = e.E_zone;
  return j;
}

// What the search lowers: E at the design eye, or (optimize.zone) its mean over the zone's eyes.
double Objective(const Installation& base, const Evaluation& e) { return base.optimize.zone.enabled ? e.E_zone : e.E; }

struct Phase {
  std::string label;
  std::vector<int> indices;  // into the full parameter vector
};

template <typename... Args>
void Log(const OptimizeOptions& options, const char* format, Args... args) {
  if (options.quiet) return;
  std::fprintf(stderr, "[optimize] ");
  std::fprintf(stderr, format, args...);
  std::fprintf(stderr, "\n");
}

// The installation as searched: its optimize spec made explicit (a glass
// piece without one gets the refractive placements, a stereo-placed one the
// sculpture's depth), and the options' render
// size, budget and seed.
Installation SearchedInstallation(const Installation& as_read, const OptimizeOptions& options) {
  Installation base = as_read;
  std::vector<OpticalElement> elements = BuildOpticalElements(as_read);
  Eigen::AlignedBox3d optics_box;
  for (const OpticalElement& e : elements) optics_box.extend(mesh::BoundingBox(e.mesh.V));
  const Eigen::AlignedBox3d target_box = mesh::BoundingBox(BuildTargetSculpture(as_read).V);
  double sight_front_mm = NAN;
  if (!as_read.optimize.given && as_read.deformation.placement == VertexPlacement::kStereo) {
    const Eigen::Vector3d eye = as_read.viewer.eye;
    const OpticsScene scene(std::move(elements));
    if (const auto hit = scene.Intersect({eye, (target_box.center() - eye).normalized()}, {})) sight_front_mm = hit->t;
  }
  base.optimize = EffectiveOptimizeSpec(as_read, optics_box, target_box, sight_front_mm);
  if (options.width > 0) base.viewer.width = options.width;
  if (options.height > 0) base.viewer.height = options.height;
  if (options.budget > 0) base.optimize.budget = options.budget;
  if (options.seed >= 0) base.optimize.seed = options.seed;
  return base;
}

EnergyConstraints ConstraintsAtStart(const Installation& base, const Evaluation& start) {
  EnergyConstraints constraints;
  constraints.workspace = base.optimize.workspace;
  constraints.max_size_mm = base.optimize.max_size_mm;
  // Most vertices seen through the optics stay so; all of them would pin a
  // sculpture behind glass in place (moved nearer, more of it shows past the glass).
  constraints.min_mapped = static_cast<int>(std::ceil(base.optimize.min_coverage * start.mapped));
  constraints.min_intended_pixels = static_cast<int>(std::ceil(base.optimize.min_coverage * start.intended_pixels));
  return constraints;
}

// Phase 1: delta and mu only (paper: they do not change the intended
// image); phase 2: every allowed parameter.
std::vector<Phase> SearchPhases(const InstallationMoves& moves) {
  std::vector<Phase> phases = {{"delta, mu", moves.DeformationParameters()}};
  if (moves.parameters().size() > 2) {
    Phase everything{"all moves", {}};
    for (int i = 0; i < static_cast<int>(moves.parameters().size()); ++i) everything.indices.push_back(i);
    phases.push_back(everything);
  }
  return phases;
}

struct SearchOutcome {
  Eigen::VectorXd x;  // the best parameters found
  int evaluations = 1;  // the start's included
  json history = json::array();
  std::vector<EnergyCurve> curves;
};

// The pattern search, phase by phase, within the installation's budget.
SearchOutcome SearchPlacements(const InstallationMoves& moves, const Installation& base, const OptimizeOptions& options,
                               const std::function<double(const Eigen::VectorXd&)>& objective, double start_value) {
  const std::vector<SearchParameter>& all = moves.parameters();
  const std::vector<Phase> phases = SearchPhases(moves);
  SearchOutcome out;
  out.x = moves.Start();
  double value = start_value;
  int iteration = 0;
  for (size_t k = 0; k < phases.size(); ++k) {
    const Phase& phase = phases[k];
    const int remaining = base.optimize.budget - out.evaluations;
    if (remaining <= 0) break;
    std::vector<SearchParameter> subset;
    for (int i : phase.indices) {
      SearchParameter p = all[i];
      p.start = out.x[i];
      subset.push_back(p);
    }
    PatternSearchOptions search;
    // The first phase gets a third of the budget when a second one follows.
    search.budget = k + 1 < phases.size() ? std::max(1, remaining / 3) : remaining;
    search.seed = base.optimize.seed + static_cast<int>(k);
    EnergyCurve curve{phase.label, {}};
    search.progress = [&](const SearchRecord& r) {
      const int done = out.evaluations + r.evaluations;
      const double best = r.best >= kInfeasible ? NAN : r.best;
      json entry = {{"iteration", iteration}, {"phase", phase.label}, {"evaluations", done},
                    {"E_best", r.best >= kInfeasible ? json(nullptr) : json(r.best)}, {"step", r.step},
                    {"move", r.move}};
      out.history.push_back(entry);
      if (options.progress) {
        entry["budget"] = base.optimize.budget;
        options.progress(entry.dump());
      }
      if (options.cancelled && options.cancelled()) throw Error("optimisation cancelled; nothing was written");
      if (std::isfinite(best)) curve.points.emplace_back(iteration, best);
      Log(options, "%-9s iteration %3d: E %8.1f after %3d evaluations (%s)", phase.label.c_str(), iteration, best, done,
          r.move.c_str());
      ++iteration;
    };
    const auto sub_objective = [&](const Eigen::VectorXd& y) {
      Eigen::VectorXd full = out.x;
      for (size_t j = 0; j < phase.indices.size(); ++j) full[phase.indices[j]] = y[j];
      return objective(full);
    };
    const PatternSearchSummary result = PatternSearch(subset, sub_objective, search, &value);
    out.evaluations += result.evaluations;
    for (size_t j = 0; j < phase.indices.size(); ++j) out.x[phase.indices[j]] = result.best_x[j];
    value = result.best;
    if (!curve.points.empty()) out.curves.push_back(curve);
  }
  return out;
}

// installation.json (the file's own render size and optimize limits), the
// sculpt outputs at the evaluation size (so their artifact counts are the
// ones optimize.json reports) and the energy plot, into `dir`.
void WriteImprovedInstallation(const Installation& best, const Installation& as_read, const Installation& base,
                               const std::filesystem::path& out_dir, const std::filesystem::path& dir,
                               std::vector<EnergyCurve> curves, double start_E) {
  Installation to_write = best;
  to_write.viewer.width = as_read.viewer.width;
  to_write.viewer.height = as_read.viewer.height;
  to_write.optimize = as_read.optimize;
  const std::string installation_text = InstallationToJson(to_write, out_dir);
  // What the user gets back must read and run: parse it as it will be read from out_dir.
  const Installation written = ParseInstallation(installation_text, out_dir / "installation.json");
  WriteTextAtomically(dir / "installation.json", installation_text);
  SculptOptions sculpt_options;
  sculpt_options.quiet = true;
  sculpt_options.width = base.viewer.width;
  sculpt_options.height = base.viewer.height;
  WriteSculptOutputs(ComputeSculpt(written, sculpt_options), dir);
  if (curves.empty()) curves.push_back({"start", {Eigen::Vector2d(0, start_E)}});
  WriteEnergyPlotPng(dir / "optimize_plot.png", curves);
}

json OptimizeReport(const Installation& base, const InstallationMoves& moves, const SearchOutcome& search,
                    const EnergyConstraints& constraints, const Evaluation& start, const Evaluation& after) {
  json changed = json::array();
  for (const InstallationMoves::Change& c : moves.Changes(search.x))
    changed.push_back({{"name", c.name}, {"from", c.from}, {"to", c.to}});
  json report;
  report["installation"] = std::filesystem::absolute(base.file).lexically_normal().string();
  report["E_before"] = start.E;
  report["E_after"] = after.E;
  const OptimizeZone& zone = base.optimize.zone;
  report["objective"] = zone.enabled ? "E averaged over optimize.zone" : "E at the design eye";
  if (zone.enabled) {
    report["zone"] = {{"half_extent_mm", ToJson(zone.grid.half_extent_mm)},
                      {"points", {zone.grid.points.x(), zone.grid.points.y(), zone.grid.points.z()}},
                      {"eyes", start.zone_eyes}, {"E_zone_before", start.E_zone}, {"E_zone_after", after.E_zone}};
  }
  report["before"] = EvaluationJson(start);
  report["after"] = EvaluationJson(after);
  report["weights"] = ArtifactCountsJson({}, base.artifacts)["weights"];
  report["evaluations"] = search.evaluations;
  report["budget"] = base.optimize.budget;
  report["seed"] = base.optimize.seed;
  report["render"] = {{"width", base.viewer.width}, {"height", base.viewer.height}};
  report["changed"] = changed;
  json searched = json::array();
  for (const SearchParameter& p : moves.parameters()) searched.push_back({{"name", p.name}, {"min", p.min}, {"max", p.max}});
  report["searched"] = searched;
  report["constraints"] = {{"min_mapped", constraints.min_mapped}, {"min_intended_pixels", constraints.min_intended_pixels},
                           {"workspace", constraints.workspace ? json{{"min", ToJson(constraints.workspace->min())},
                                                                      {"max", ToJson(constraints.workspace->max())}}
                                                               : json(nullptr)},
                           {"max_size_mm", constraints.max_size_mm ? json(*constraints.max_size_mm) : json(nullptr)}};
  report["history"] = search.history;
  report["images"] = {"optimize_plot.png", "view_artifacts.png", "side_view.png"};
  return report;
}

}  // namespace

void OptimizeOptions::Check() const {
  if (budget < 0 || budget > 100000) throw Error("--budget " + std::to_string(budget) + ": must be in 1..100000 (0 = the installation's)");
  if (seed < -1) throw Error("--seed " + std::to_string(seed) + ": must be >= 0");
  if (width < 0 || height < 0 || width > 16384 || height > 16384) {
    throw Error("render size " + std::to_string(width) + "x" + std::to_string(height) + ": each side must be in 8..16384");
  }
}

OptimizeSummary RunOptimize(const std::filesystem::path& installation_file, const std::filesystem::path& out_dir,
                            const OptimizeOptions& options) {
  options.Check();
  const auto t0 = std::chrono::steady_clock::now();
  const Installation as_read = LoadInstallation(installation_file);
  const Installation base = SearchedInstallation(as_read, options);
  const std::string file = base.file.filename().string();

  Log(options, "building the optics and tracing the sculpture of %s", file.c_str());
  const ArtifactEnergy energy(base);
  const Evaluation start = energy.Evaluate(base);
  if (start.mapped == 0) {
    throw Error(file + ": no vertex of the sculpture is seen through the optics from viewer.eye; nothing to optimise");
  }
  const double delta0 = base.deformation.delta ? *base.deformation.delta : start.d_min / start.diagonal;
  const InstallationMoves moves(base, mesh::BoundingBox(energy.local_sculpture().V).center(), delta0);
  if (!as_read.optimize.given && !IsRefractive(as_read) && as_read.deformation.placement == VertexPlacement::kStereo) {
    Log(options, "no optimize key, stereo placement: searching the sculpture's depth too (+-%.0f mm), towards where both eyes are served",
        base.optimize.sculpture_depth_mm);
  }
  if (!as_read.optimize.given && IsRefractive(as_read)) {
    const Eigen::AlignedBox3d& w = *base.optimize.workspace;
    Log(options,
        "no optimize key: searching the refractive placements (depth +-%.0f mm, rotation +-%.0f deg, eye height +-%.0f mm) "
        "on the plinth [%.0f %.0f %.0f]..[%.0f %.0f %.0f] mm",
        base.optimize.sculpture_depth_mm, base.optimize.sculpture.rotate_deg.x(), base.optimize.viewer_translate_mm.z(),
        w.min().x(), w.min().y(), w.min().z(), w.max().x(), w.max().y(), w.max().z());
  }

  const EnergyConstraints constraints = ConstraintsAtStart(base, start);
  std::string start_violation;
  const double start_infeasibility = ConstraintViolation(start, constraints, &start_violation);
  if (start_infeasibility > 0) Log(options, "the start violates a constraint: %s", start_violation.c_str());

  // E counts pixels, and a sculpture moved away covers fewer of them: the
  // search ranks candidates by E at the start's image size, so shrinking the
  // sculpture in view is no gain (delta and mu keep the size, and E itself).
  const auto objective = [&](const Eigen::VectorXd& x) {
    const Evaluation e = energy.Evaluate(moves.Apply(x));
    const double violation = ConstraintViolation(e, constraints);
    return violation > 0 ? kInfeasible * (1 + violation)
                         : Objective(base, e) * start.intended_pixels / std::max(1, e.intended_pixels);
  };
  // D (disparity) exists with stereo placement only.
  const bool stereo = base.deformation.placement == VertexPlacement::kStereo;
  auto counts = [&](const Evaluation& e) {
    char text[96];
    std::snprintf(text, sizeof text, stereo ? "R %d, O %d, P %d, D %d" : "R %d, O %d, P %d", e.R, e.O, e.P, e.D);
    return std::string(text);
  };
  Log(options, "E = %.1f (%s) at the start; budget %d evaluations, seed %d", start.E, counts(start).c_str(),
      base.optimize.budget, base.optimize.seed);
  if (base.optimize.zone.enabled) {
    Log(options, "minimising E averaged over %d eyes of optimize.zone: %.1f at the start", start.zone_eyes, start.E_zone);
  }
  const SearchOutcome search = SearchPlacements(moves, base, options, objective,
                                                start_infeasibility > 0 ? kInfeasible * (1 + start_infeasibility)
                                                                        : Objective(base, start));

  const Installation best = moves.Apply(search.x);
  const Evaluation after = energy.Evaluate(best);
  std::string why;
  if (ConstraintViolation(after, constraints, &why) > 0) {
    throw Error(file + ": no placement within the optimize limits satisfies every constraint (" + why +
                "); widen optimize.workspace or optimize.max_size_mm, or allow more moves");
  }
  Log(options, "E = %.1f (%s) after %d evaluations; writing %s", after.E, counts(after).c_str(), search.evaluations,
      out_dir.string().c_str());

  StagingDir staging(out_dir);
  WriteImprovedInstallation(best, as_read, base, out_dir, staging.path(), search.curves, Objective(base, start));
  json report = OptimizeReport(base, moves, search, constraints, start, after);
  report["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string text = report.dump(2) + "\n";
  WriteTextAtomically(staging.path() / "optimize.json", text);
  staging.Commit();

  OptimizeSummary summary;
  summary.json = text;
  summary.E_before = start.E;
  summary.E_after = after.E;
  summary.E_zone_before = start.E_zone;
  summary.E_zone_after = after.E_zone;
  summary.evaluations = search.evaluations;
  return summary;
}

}  // namespace anamorph::optics
