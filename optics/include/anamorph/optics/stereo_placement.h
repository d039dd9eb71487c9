#pragma once
// Stereo placement: a target vertex placed where the last outgoing rays of
// both eyes' paths to it meet, so that a real point there is seen by each eye
// in the direction of the target point and so at the target's depth. For a
// plane mirror this is the exact mirror image; for a concave mirror the real
// image in front of it. Where the two rays diverge (meet behind the optics,
// as deep behind a convex mirror) or took different paths, no position
// satisfies both eyes: those vertices are reported as unrealisable.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"

namespace anamorph::optics {

struct StereoPlacement {
  Eigen::Vector3d left_eye = Eigen::Vector3d::Zero(), right_eye = Eigen::Vector3d::Zero();
  mesh::Vertices position;               // #V x 3: midpoint of the two rays' closest approach (where realisable)
  std::vector<std::uint8_t> realisable;  // #V: both eyes' paths left the optics alike and their rays meet in front
  std::vector<std::uint8_t> unserved;    // #V: seen through the optics by the design eye, but not realisable
  std::vector<double> residual_mm;       // #V: the rays' distance at closest approach (0 where not realisable)
  std::vector<double> meet_mm;           // #V: how far along the last rays they meet (0 where not realisable)
  // #V: the residual as the vertical disparity it causes, the angle it
  // subtends over the path from the eye (arcmin; 0 where not realisable).
  // Set by PlaceForBothEyes, which knows the target.
  std::vector<double> disparity_arcmin;
  int realisable_count = 0;              // vertices placed for both eyes
  int unrealisable = 0;                  // vertices the design eye sees through the optics that no position serves
  double residual_median_mm = 0, residual_max_mm = 0;  // over the realisable vertices
  double disparity_median_arcmin = 0, disparity_max_arcmin = 0;
};

// The eyes at viewer.eye -/+ ipd/2 along the viewer's horizontal (the view
// direction crossed with up): {left, right}.
std::pair<Eigen::Vector3d, Eigen::Vector3d> EyePair(const CameraSpec& viewer, double ipd_mm);

// Where the last rays of `left` and `right` (the paths of the same target
// from the two eyes) meet. `design` (the paths from viewer.eye) says which
// vertices are seen through the optics at all.
StereoPlacement MeetRays(const VertexPaths& design, const VertexPaths& left, const VertexPaths& right);

// Traces `target` from both eyes and meets their rays.
StereoPlacement PlaceForBothEyes(const OpticsScene& scene, const CameraSpec& viewer, double ipd_mm, const mesh::TriMesh& target,
                                 const VertexPaths& design, const TraceOptions& options);

// Moves the realisable vertices of `V` (#V x 3, their delta/mu places) the
// `blend` share of the way to where both eyes' rays meet (1: all the way);
// the others stay. Returns how many moved.
int MoveWhereRaysMeet(const StereoPlacement& stereo, double blend, mesh::Vertices& V);

// The box the deformed sculpture has with full stereo placement (blend 1),
// from `placed` (#V x 3) of any placement with the same delta/mu and other
// deformation options: the vertices no position serves, and those not seen
// through the optics, are where delta/mu put them in every placement. So a
// delta/mu change costs a pass over the vertices, not a trace from both eyes.
Eigen::AlignedBox3d StereoPlacedBox(const StereoPlacement& stereo, const mesh::Vertices& placed);

// One row per vertex seen through the optics by the design eye:
// vertex,realisable,residual_mm,disparity_arcmin,depth_error_mm, where the
// depth error is how far the placed vertex (`placed`, #V x 3) lies from where
// both eyes' rays meet (0 for full stereo placement; what delta/mu or a blend
// costs). The last three are empty for a vertex no position serves.
std::string StereoVerticesCsv(const StereoPlacement& stereo, const mesh::Vertices& placed);

}  // namespace anamorph::optics
