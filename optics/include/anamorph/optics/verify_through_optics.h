#pragma once
// How a sculpture looks through other optics than the ones it was computed
// against: a sculpture made for the scanned (or the measured) mirror, seen in
// the mirror as it really is, or after it was polished again.
#include <vector>

#include "anamorph/optics/optical_element.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/verification.h"

namespace anamorph::optics {

// The physical view of `result`'s deformed sculpture through `optics`, from
// the same eye and at the same size, compared with its intended view; that
// physical view too when `physical` is given.
VerificationStats VerifyThroughOptics(const SculptResult& result, std::vector<OpticalElement> optics,
                                      ViewBuffer* physical = nullptr);

}  // namespace anamorph::optics
