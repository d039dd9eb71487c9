#pragma once
// The fab step of the workshop loop.
// Run on a piece folder: the module's own function with the conventional
// inputs and outputs, then step.json. Before it runs, the step warns
// (through `progress`) about stale steps it builds on.
#include "anamorph/fab/fab.h"
#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"

namespace anamorph::piece {

// PIECE/optimize/sculpture.ply if the optimize step has run, else
// PIECE/sculpt/sculpture.ply -> PIECE/fab/.
fab::FabOutput RunFabStep(const PieceLayout& piece, const fab::FabOptions& options, const StepProgress& progress = {});

}  // namespace anamorph::piece
