#pragma once
// The "optimize" key of an installation file: what `anamorph optimize` may
// change and within which limits (paper §3.6: the artist fixes the room, the
// search moves the rest).
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "anamorph/optics/viewing_zone_options.h"

namespace anamorph::optics {

struct Interval {
  double min = 0, max = 0;
};

// How far a group may move from where the installation file puts it, per
// axis; 0 locks that axis.
struct MoveLimits {
  Eigen::Vector3d translate_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero();
  bool Any() const { return (translate_mm.array() > 0).any() || (rotate_deg.array() > 0).any(); }
};

struct OptimizeSpec {
  std::optional<Interval> delta;  // bounds on delta; default [delta0 / 4, 4 delta0]
  Interval mu{0.5, 2.0};          // bounds on mu
  Eigen::Vector3d viewer_translate_mm = Eigen::Vector3d::Zero();  // eye and look_at move together
  MoveLimits sculpture;           // rigid moves of the target sculpture (rotation about its centre)
  double sculpture_depth_mm = 0;  // the sculpture's move along the eye's line of sight through its centre
  MoveLimits optics;              // rigid moves of every optical element (rotation about its origin)
  std::optional<Eigen::AlignedBox3d> workspace;  // the deformed sculpture must fit inside
  std::optional<double> max_size_mm;             // longest side of the deformed sculpture's box
  double min_coverage = 0.9;  // the intended view must keep this fraction of its sculpture pixels
  int budget = 200;           // evaluations of E
  int seed = 1;               // random kicks out of local minima
  OptimizeZone zone;          // enabled: minimise E averaged over these eye positions
  bool given = false;         // the installation file has an "optimize" key (else defaults apply)
  // Throws anamorph::Error naming `where` (e.g. "installation.json: optimize"), the field and the rule.
  void Check(const std::string& where) const;
};

}  // namespace anamorph::optics
