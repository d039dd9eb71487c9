#pragma once
// One deflectometry frame as the screen must show it, as PNG bytes
// (deflect::RenderFrame, as `anamorph deflect patterns` writes its files).
#include <string>

#include "anamorph/deflect/patterns.h"

namespace anamorph::studio {

// `fringes` is the spec the frame belongs to (the rig's fringes for the
// measure sequence, its reference_fringes for the reference sequence).
std::string FringeFramePng(const deflect::Frame& frame, const deflect::FringeSpec& fringes, const deflect::Screen& screen);

}  // namespace anamorph::studio
