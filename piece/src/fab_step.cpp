#include "anamorph/mesh/error.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/fab_step.h"
#include "stale_warnings.h"

namespace anamorph::piece {
namespace {

// A sculpture deformed for a stand-in (the dome predicted before the mirror
// was scanned) fits the prediction, not the mirror: fab says so.
std::vector<std::string> StandInWarnings(const std::filesystem::path& step_dir) {
  std::vector<std::string> warnings;
  const std::optional<StepRecord> record = ReadStepRecord(step_dir);
  if (!record) return warnings;
  for (const InputRecord& i : record->inputs) {
    if (i.stands_in_for.empty()) continue;
    warnings.push_back("the sculpture was deformed for " + i.path + ", which stood in for " + i.stands_in_for +
                       " (not made then): the casting fits the prediction, not the real mirror");
  }
  return warnings;
}

}  // namespace

fab::FabOutput RunFabStep(const PieceLayout& piece, const fab::FabOptions& options, const StepProgress& progress) {
  std::filesystem::path input = piece.optimize() / "sculpture.ply";
  if (!std::filesystem::exists(input)) input = piece.sculpt() / "sculpture.ply";
  if (!std::filesystem::exists(input)) {
    throw Error("no deformed sculpture in " + piece.root().string() + "; run `anamorph sculpt` (or `anamorph optimize`) on it first");
  }
  const std::vector<std::string> stand_ins = StandInWarnings(input.parent_path());
  if (progress) {
    for (const std::string& w : internal::StaleUpstreamWarnings(piece, "fab")) progress("warning: " + w);
    for (const std::string& w : stand_ins) progress("warning: " + w);
  }
  StepRecord record = MakeStepRecord(piece, "fab", {input});
  const fab::FabOutput out = fab::RunFab(input, piece.fab(), options, progress);
  const fab::FabResult& r = out.result;
  record.options = {{"hollow", options.hollow}, {"wall_mm", options.hollow_options.wall_mm},
                    {"shrink_percent", options.shrink.percent}, {"alloy", options.alloy}};
  record.results = {{"solid", r.output_check.IsSolid()}, {"triangles", r.casting.NumFaces()},
                    {"volume_mm3", r.volume_mm3}, {"mass_g", r.mass_g}};
  record.warnings = stand_ins;
  record.warnings.insert(record.warnings.end(), r.warnings.begin(), r.warnings.end());
  WriteStepRecord(piece.fab(), record);
  return out;
}

}  // namespace anamorph::piece
