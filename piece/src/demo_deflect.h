#pragma once
// The demo's deflectometry step: the polishing left a ripple and a dent the
// scan could not see. The mirror as polished (the scan plus them) is
// photographed on a simulated rig aimed at the part of the mirror the
// sculpture is seen in, the deflect step measures it, and the sculptures made
// for the scan and for the measurement are both seen in the polished mirror.
#include <nlohmann/json.hpp>

#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_progress.h"

namespace anamorph::piece::internal {

struct PolishOptions {
  double ripple_amplitude_mm = 0.1;  // the polishing ripple: 0.1 mm over 150 mm
  double ripple_wavelength_mm = 150;
  double ripple_angle_deg = 30;
  double dent_depth_mm = 0.005;
  double dent_sigma_mm = 20;
  unsigned seed = 7;  // the rig's camera noise
};

// Writes PIECE/demo/polished_mirror.ply (the truth) and the error pictures of
// both sculptures seen in it, PIECE/rig/ (the simulated photos and true rig)
// and PIECE/deflect/ (the step); returns the figures for demo.json.
nlohmann::json MeasurePolishedMirror(const PieceLayout& piece, const PolishOptions& polish, const StepProgress& log);

}  // namespace anamorph::piece::internal
