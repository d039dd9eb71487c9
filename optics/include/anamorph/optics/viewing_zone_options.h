#pragma once
// The "viewing_zone" key of an installation file (issue 15): a visitor moves,
// so `sculpt` also verifies the sculpture from a grid of eye positions around
// the design eye, and `optimize` may minimise E averaged over a small grid.
// Apart from the evaluation (viewing_zone.h), so that reading an installation
// needs no tracer.
#include <optional>
#include <string>

#include <Eigen/Core>

namespace anamorph::optics {

// Eye positions in the viewer's own frame: x along the camera's right, y
// along its up, z along the view direction, centred on the design eye.
struct ViewingZoneGrid {
  Eigen::Vector3d half_extent_mm{150, 100, 300};  // the grid spans -h..+h on each axis
  Eigen::Vector3i points{5, 5, 3};                // per axis; odd, so the design eye is the centre point
  int Count() const { return points.x() * points.y() * points.z(); }
  // The offset of point (i, j, k) in the viewer frame, mm.
  Eigen::Vector3d Offset(int i, int j, int k) const;
  // Throws anamorph::Error naming `where` (e.g. "installation.json.viewing_zone"), the field, its value and the rule.
  void Check(const std::string& where) const;
  bool operator==(const ViewingZoneGrid&) const = default;
};

struct ViewingZoneOptions {
  bool enabled = true;
  ViewingZoneGrid grid;
  // Render size of each zone point; 0 = the verification render's, scaled
  // down to at most kDefaultZoneSide on its longer side (the grid renders
  // many views: its cost stays a few verification renders).
  int width = 0, height = 0;
  // The floor the sweet spot is marked on (world z, +Z up); none = the
  // lowest point of the optics and of the deformed sculpture.
  std::optional<double> floor_z_mm;
  static constexpr int kDefaultZoneSide = 128;
  // The zone's render size for a verification render of `width` x `height`.
  Eigen::Vector2i RenderSize(int verification_width, int verification_height) const;
  void Check(const std::string& where) const;
  bool operator==(const ViewingZoneOptions&) const = default;
};

// The "zone" key of "optimize": E averaged over its own small grid (default
// off; 3 x 3 x 1 eyes, so an evaluation costs 9 physical renders, not 75).
struct OptimizeZone {
  bool enabled = false;
  ViewingZoneGrid grid{{150, 100, 300}, {3, 3, 1}};
  bool operator==(const OptimizeZone&) const = default;
};

}  // namespace anamorph::optics
