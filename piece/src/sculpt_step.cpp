#include "anamorph/mesh/error.h"
#include "anamorph/optics/installation.h"
#include "anamorph/piece/predicted_dome.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/sculpt_step.h"
#include "stale_warnings.h"

namespace anamorph::piece {
namespace {

// The record of a step on the installation, with every file it names as an
// input (what sculpt and optimize depend on): a predicted optic's stand-in
// is recorded with the file it stands in for, and said as a warning; a scan
// with the file of the deflectometry measurement that would replace it.
StepRecord InstallationStepRecord(const PieceLayout& piece, const std::string& step, const StepProgress& progress) {
  const optics::Installation inst = LoadPieceInstallation(piece);
  std::vector<std::filesystem::path> inputs = {piece.installation()};
  std::vector<std::string> stands_in_for = {""}, superseded_by = {""};
  if (!inst.sculpture.mesh.empty()) {
    inputs.push_back(inst.sculpture.mesh);
    stands_in_for.emplace_back();
    superseded_by.emplace_back();
  }
  for (const optics::ElementSpec& e : inst.optics) {
    if (e.mesh.empty()) continue;
    inputs.push_back(e.TracedMesh());
    stands_in_for.push_back(e.predicted ? PathInPiece(piece, e.mesh) : "");
    // The scan is replaced by the mirror as measured by deflectometry, if that is ever made.
    superseded_by.push_back(!e.measured && !e.measured_mesh.empty() ? PathInPiece(piece, e.measured_mesh) : "");
  }
  StepRecord record = MakeStepRecord(piece, step, inputs);
  for (size_t i = 0; i < inputs.size(); ++i) {
    record.inputs[i].stands_in_for = stands_in_for[i];
    record.inputs[i].superseded_by = superseded_by[i];
  }
  record.warnings = PredictedOpticsWarnings(piece, inst);
  if (progress) {
    for (const std::string& w : record.warnings) progress("warning: " + w);
  }
  return record;
}

void WarnStale(const PieceLayout& piece, const std::string& step, const StepProgress& progress) {
  if (!progress) return;
  for (const std::string& w : internal::StaleUpstreamWarnings(piece, step)) progress("warning: " + w);
}

}  // namespace

optics::SculptSummary RunSculptStep(const PieceLayout& piece, const optics::SculptOptions& options,
                                    const StepProgress& progress) {
  WarnStale(piece, "sculpt", progress);
  StepRecord record = InstallationStepRecord(piece, "sculpt", progress);
  const optics::SculptSummary s = optics::RunSculpt(piece.installation(), piece.sculpt(), options);
  record.options = {{"width", options.width}, {"height", options.height}};
  const nlohmann::json summary = nlohmann::json::parse(s.json);
  record.results = {{"agreement", s.agreement}, {"error_px_p95", s.error_px_p95}, {"mapped", s.mapped},
                    {"artifacts", summary["artifacts"]}, {"bbox_mm", summary["sculpture"]["bbox_mm"]}};
  if (s.unmapped > 0) record.warnings.push_back(std::to_string(s.unmapped) + " vertices are not seen through the optics");
  WriteStepRecord(piece.sculpt(), record);
  return s;
}

optics::OptimizeSummary RunOptimizeStep(const PieceLayout& piece, const optics::OptimizeOptions& options,
                                        const StepProgress& progress) {
  WarnStale(piece, "optimize", progress);
  StepRecord record = InstallationStepRecord(piece, "optimize", progress);
  const optics::OptimizeSummary s = optics::RunOptimize(piece.installation(), piece.optimize(), options);
  record.options = {{"budget", options.budget}, {"seed", options.seed}, {"width", options.width}};
  record.results = {{"E_before", s.E_before}, {"E_after", s.E_after}, {"evaluations", s.evaluations}};
  WriteStepRecord(piece.optimize(), record);
  return s;
}

}  // namespace anamorph::piece
