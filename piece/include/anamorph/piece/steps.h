#pragma once
// Each step of the workshop loop run on a piece folder: the module's own
// function with the conventional inputs and outputs, then step.json. Before
// it runs, a step warns (through `progress`) about stale steps it builds on.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/fab/fab.h"
#include "anamorph/optics/optimize.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/piece/layout.h"
#include "anamorph/press/controller.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::piece {

using StepProgress = std::function<void(const std::string&)>;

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

// PIECE/installation.json -> PIECE/sculpt/.
optics::SculptSummary RunSculptStep(const PieceLayout& piece, const optics::SculptOptions& options,
                                    const StepProgress& progress = {});

// PIECE/installation.json -> PIECE/optimize/ (the improved installation is
// written there; PIECE/installation.json is left as the artist wrote it).
optics::OptimizeSummary RunOptimizeStep(const PieceLayout& piece, const optics::OptimizeOptions& options,
                                        const StepProgress& progress = {});

// PIECE/optimize/sculpture.ply if the optimize step has run, else
// PIECE/sculpt/sculpture.ply -> PIECE/fab/.
fab::FabOutput RunFabStep(const PieceLayout& piece, const fab::FabOptions& options, const StepProgress& progress = {});

// The scan files of PIECE/scans/, sorted by name.
std::vector<std::filesystem::path> ScanFiles(const PieceLayout& piece);

}  // namespace anamorph::piece
