#include "anamorph/mesh/error.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/steps.h"
#include "stale_warnings.h"

namespace anamorph::piece {

fab::FabOutput RunFabStep(const PieceLayout& piece, const fab::FabOptions& options, const StepProgress& progress) {
  std::filesystem::path input = piece.optimize() / "sculpture.ply";
  if (!std::filesystem::exists(input)) input = piece.sculpt() / "sculpture.ply";
  if (!std::filesystem::exists(input)) {
    throw Error("no deformed sculpture in " + piece.root().string() + "; run `anamorph sculpt` (or `anamorph optimize`) on it first");
  }
  if (progress) {
    for (const std::string& w : internal::StaleUpstreamWarnings(piece, "fab")) progress("warning: " + w);
  }
  StepRecord record = MakeStepRecord(piece, "fab", {input});
  const fab::FabOutput out = fab::RunFab(input, piece.fab(), options, progress);
  const fab::FabResult& r = out.result;
  record.options = {{"hollow", options.hollow}, {"wall_mm", options.hollow_options.wall_mm},
                    {"shrink_percent", options.shrink.percent}, {"alloy", options.alloy}};
  record.results = {{"solid", r.output_check.IsSolid()}, {"triangles", r.casting.NumFaces()},
                    {"volume_mm3", r.volume_mm3}, {"mass_g", r.mass_g}};
  record.warnings = r.warnings;
  WriteStepRecord(piece.fab(), record);
  return out;
}

}  // namespace anamorph::piece
