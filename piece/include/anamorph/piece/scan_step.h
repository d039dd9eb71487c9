#pragma once
// The scan step of the workshop loop, from scans or from photos.
// Run on a piece folder: the module's own function with the conventional
// inputs and outputs, then step.json. Before it runs, the step warns
// (through `progress`) about stale steps it builds on.
#include <filesystem>
#include <vector>

#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::piece {

// Every file in PIECE/scans/ -> PIECE/scan/ (mirror.ply in the mirror's own
// frame, summary.json, deviation.png); compared with PIECE/press/dome.ply
// when the press step has run.
scan::ScanResult RunScanStep(const PieceLayout& piece, scan::ScanOptions options, const StepProgress& progress = {});

// PIECE/photos/ -> PIECE/scan/ as RunScanStep, through scan::RunPhotoScan
// (COLMAP, or the model in model_dir); the die diameter of PIECE/press.json is
// the prior the mirror's rim is checked against (and the mirror's circle),
// unless options give one.
scan::PhotoScanResult RunPhotoScanStep(const PieceLayout& piece, scan::PhotoOptions photo_options,
                                       scan::ScanOptions options, const StepProgress& progress = {},
                                       const std::filesystem::path& model_dir = {});

// The scan files of PIECE/scans/, sorted by name.
std::vector<std::filesystem::path> ScanFiles(const PieceLayout& piece);

}  // namespace anamorph::piece
