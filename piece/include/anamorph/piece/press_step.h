#pragma once
// The press step of the workshop loop.
// Run on a piece folder: the module's own function with the conventional
// inputs and outputs, then step.json. Before it runs, the step warns
// (through `progress`) about stale steps it builds on.
#include <atomic>
#include <string>

#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"
#include "anamorph/press/controller.h"

namespace anamorph::piece {

struct PressStepOptions {
  std::string modbus_url;        // overrides press.json (e.g. the simulator's tcp://127.0.0.1:PORT)
  std::string gauge_device;      // overrides press.json
  double target_height_mm = -1;  // overrides press.json when > 0
  const std::atomic<bool>* stop = nullptr;
  bool reset = false;
  bool quiet = false;
};

// PIECE/press.json -> PIECE/press/ (run.csv, summary.json, run.png) and
// PIECE/press/dome.ply, the dome predicted from the height reached.
press::RunSummary RunPressStep(const PieceLayout& piece, const PressStepOptions& options, const StepProgress& progress = {});

}  // namespace anamorph::piece
