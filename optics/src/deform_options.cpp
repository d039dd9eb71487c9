// Apart from the deformation itself, so that reading an installation (and its
// fuzz harness) needs no tracer.
#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/deform.h"

namespace anamorph::optics {

void DeformOptions::Check() const {
  if (delta && !(*delta > 0 && std::isfinite(*delta))) {
    throw Error("deformation.delta = " + Str(*delta) + ": must be > 0 or \"auto\"");
  }
  if (!(mu > 0 && std::isfinite(mu))) throw Error("deformation.mu = " + Str(mu) + ": must be > 0");
  if (!(max_stretch == 0 || (max_stretch > 1 && std::isfinite(max_stretch)))) {
    throw Error("deformation.max_stretch = " + Str(max_stretch) + ": must be > 1 (or 0 for no limit)");
  }
  if (!(ipd_mm > 0 && ipd_mm <= 500)) throw Error("deformation.ipd_mm = " + Str(ipd_mm) + ": must be in (0, 500]");
  if (!(stereo_blend >= 0 && stereo_blend <= 1)) {
    throw Error("deformation.stereo_blend = " + Str(stereo_blend) + ": must be in [0, 1] (1 = stereo, 0 = delta/mu)");
  }
}

}  // namespace anamorph::optics
