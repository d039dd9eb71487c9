#include <nlohmann/json.hpp>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/piece/press_step.h"
#include "anamorph/press/dome_mesh.h"
#include "anamorph/press/press_config.h"
#include "stale_warnings.h"

namespace anamorph::piece {

press::RunSummary RunPressStep(const PieceLayout& piece, const PressStepOptions& options, const StepProgress& progress) {
  if (!std::filesystem::exists(piece.press_config())) {
    throw Error(piece.press_config().string() + " is missing; `anamorph new` writes one, or copy a press configuration there");
  }
  press::PressConfig config = press::LoadPressConfig(piece.press_config());
  config.Override(options.modbus_url, options.gauge_device, options.target_height_mm);
  config.Check();
  std::vector<std::filesystem::path> inputs = {piece.press_config()};
  if (std::filesystem::exists(piece.material())) inputs.push_back(piece.material());
  StepRecord record = MakeStepRecord(piece, "press", inputs);

  press::RunOptions run;
  run.out_dir = piece.press();
  run.quiet = options.quiet;
  run.stop = options.stop;
  run.reset = options.reset;
  if (progress) run.progress = progress;
  const press::RunSummary summary = press::RunPress(config, run);

  if (summary.state == "done" && summary.final_height_mm > 0) {
    mesh::SaveMesh(piece.press() / "dome.ply", press::MakeDomeMesh(config.die_diameter_mm / 2, summary.final_height_mm));
  }
  record.options = {{"modbus", config.modbus.url}, {"gauge", config.GaugeName()},
                    {"target_height_mm", config.target_height_mm}};
  record.results = {{"state", summary.state},
                    {"final_height_mm", summary.final_height_mm},
                    {"target_height_mm", summary.target_height_mm},
                    {"peak_pressure_bar", summary.peak_pressure_bar},
                    {"faults", summary.faults.size()}};
  for (const press::RunFault& f : summary.faults) record.warnings.push_back(f.code + ": " + f.message);
  WriteStepRecord(piece.press(), record);
  return summary;
}

}  // namespace anamorph::piece
