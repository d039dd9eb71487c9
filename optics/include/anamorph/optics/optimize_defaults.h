#pragma once
// What `anamorph optimize` may change when an installation has no
// "optimize" key. A refractive piece (every optical element a dielectric)
// works or fails by where its sculpture stands behind the glass, so the
// search frees the placements that matter for refraction: the sculpture's
// depth along the line of sight, its rotation, and the eye height, with the
// deformed sculpture kept on a plinth behind the optics. With stereo
// placement the target's depth is freed too, so the search can bring it
// into the volume where both eyes are served. Any other installation keeps
// the OptimizeSpec defaults (delta and mu only).
#include <cmath>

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
// key or is neither refractive nor stereo-placed; otherwise the defaults above, worked out
// from the world boxes of the optics and of the target, and for stereo
// placement from `sight_front_mm`: how far from the eye the line of sight to
// the target's centre first meets an optic (NaN: the optics box's front).
// Budget, seed and the other limits keep the installation's values.
OptimizeSpec EffectiveOptimizeSpec(const Installation& installation, const Eigen::AlignedBox3d& optics_box,
                                   const Eigen::AlignedBox3d& target_box, double sight_front_mm = NAN,
                                   const RefractiveDefaults& defaults = {});

}  // namespace anamorph::optics
