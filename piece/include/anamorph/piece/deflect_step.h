#pragma once
// The deflectometry step of the workshop loop: the polished mirror's slopes
// measured from fringe photos correct the scanned shape, so that sculpt
// computes against the mirror as polished.
#include <filesystem>
#include <vector>

#include "anamorph/deflect/decode.h"
#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"

namespace anamorph::piece {

// PIECE/rig/ (a calibrated rig.json, the photos in measure/ and reference/)
// with PIECE/scan/mirror.ply as the height prior (the rig's fixture frame is
// the scan's mirror frame) -> PIECE/deflect/: mirror.ply (the scan corrected
// by the measured slopes, carrying the measured normals), the slope and
// height maps and summary.json, then step.json. An installation's optic with
// "measured_mesh": "deflect/mirror.ply" traces it from then on.
// Throws anamorph::Error, writing nothing, when the scan or the rig is
// missing or the photos are bad.
deflect::DecodeResult RunDeflectStep(const PieceLayout& piece, deflect::DecodeOptions options,
                                     const StepProgress& progress = {});

// The files the step reads: rig.json and every photo of measure/ and reference/, sorted.
std::vector<std::filesystem::path> DeflectInputs(const PieceLayout& piece);

}  // namespace anamorph::piece
