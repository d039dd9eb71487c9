#pragma once
// Internal header. The joint refinement of a rig's calibration (Ceres): the
// camera's intrinsics and distortion (k3 held at its start), its pose, the
// screen's pose and every ChArUco view's board pose, over three kinds of
// observation, each a reprojection in camera pixels:
//  - ChArUco corners (board poses unknown: they carry the intrinsics);
//  - points on the reference markers' outer edges (fixture positions known:
//    they tie the camera to the fixture), their distance across the edge
//    only, less one edge offset shared by all (blur and the camera response
//    move a half-way crossing outwards of the black square by the same
//    amount everywhere);
//  - the flat reference mirror's decoded fringes: the screen point a pixel
//    sees, reflected in z = mirror_z (they carry the screen pose).
// Each term is weighted by its own RMS (two solves), with a Huber loss at
// 2.5 of those RMS, so a stray corner or a pixel on the reflection's rim
// cannot pull the rest.
#include <Eigen/Geometry>
#include <vector>

#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

struct CharucoView {
  std::vector<Eigen::Vector3d> board;    // corner positions in the board frame (mm)
  std::vector<Eigen::Vector2d> pixels;   // where they were found
  Eigen::Isometry3d camera_from_board;   // start
};

struct MarkerEdgeObservation {
  Eigen::Vector3d from, to;  // the side's world corners (mm)
  double along = 0;          // fraction from `from` to `to`
  Eigen::Vector3d centre;    // the marker's centre (decides which side is outside)
  Eigen::Vector2d pixel;
};

struct ReflectionObservation {
  Eigen::Vector2d pixel;
  Eigen::Vector2d screen_mm;  // the decoded screen point, screen frame
};

struct CalibrationObservations {
  std::vector<CharucoView> views;
  std::vector<MarkerEdgeObservation> edges;
  std::vector<ReflectionObservation> reflections;
  double mirror_z_mm = 0;
};

struct RefinementSummary {
  double charuco_rms_px = 0, edge_rms_px = 0, reflection_rms_px = 0;  // unweighted, after the last solve
  double edge_offset_px = 0;
  int iterations = 0;
  bool converged = false;
};

// `camera` (intrinsics, world_from_camera) and `screen` (world_from_screen)
// are the start and receive the result; views' board poses are refined in place.
RefinementSummary RefineJointly(CalibrationObservations* observations, Camera* camera, Screen* screen);

}  // namespace anamorph::deflect
