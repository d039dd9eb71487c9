#pragma once
// The sculpt and optimize steps of the workshop loop.
// Run on a piece folder: the module's own function with the conventional
// inputs and outputs, then step.json. Before it runs, the step warns
// (through `progress`) about stale steps it builds on.
#include "anamorph/optics/optimize.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"

namespace anamorph::piece {

// PIECE/installation.json -> PIECE/sculpt/.
optics::SculptSummary RunSculptStep(const PieceLayout& piece, const optics::SculptOptions& options,
                                    const StepProgress& progress = {});

// PIECE/installation.json -> PIECE/optimize/ (the improved installation is
// written there; PIECE/installation.json is left as the artist wrote it).
optics::OptimizeSummary RunOptimizeStep(const PieceLayout& piece, const optics::OptimizeOptions& options,
                                        const StepProgress& progress = {});

}  // namespace anamorph::piece
