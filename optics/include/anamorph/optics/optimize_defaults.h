#pragma once
// What `anamorph optimize` may change when an installation has no
// "optimize" key. A refractive piece (every optical element a dielectric)
// works or fails by where its sculpture stands behind the glass, so the
// search frees the placements that matter for refraction: the sculpture's
// depth along the line of sight, its rotation, and the eye height, with the
// deformed sculpture kept on a plinth behind the optics. Any other
// installation keeps the OptimizeSpec defaults (delta and mu only).
#include <Eigen/Geometry>

#include "anamorph/optics/installation.h"

namespace anamorph::optics {

struct RefractiveDefaults {
  double depth_fraction = 0.9;   // depth move: this share of the gap between optics and target
  double rotate_deg = 30;        // per axis
  double eye_height_fraction = 0.5;  // eye height move: this share of the optics' height
  double plinth_depth = 4;       // plinth reaches this many optics diagonals behind the optics' centre
  double plinth_margin = 1;      // and this many optics sizes beside, above and below them
};

bool IsRefractive(const Installation& installation);

// The spec to search with: the installation's own when it has an "optimize"
// key or is not refractive; otherwise the refractive defaults, worked out
// from the world boxes of the optics and of the target. Budget, seed and the
// other limits keep the installation's values.
OptimizeSpec EffectiveOptimizeSpec(const Installation& installation, const Eigen::AlignedBox3d& optics_box,
                                   const Eigen::AlignedBox3d& target_box, const RefractiveDefaults& defaults = {});

}  // namespace anamorph::optics
