#pragma once
// Rig calibration from photos. A stepwise start with OpenCV, then one joint
// refinement (Ceres) of everything over all the photos:
//  1. intrinsics and distortion from the ChArUco views (charuco/*.png,
//     calibrateCameraCharuco on corners refined in calib3d's pixel
//     convention; corners far from that first fit are dropped);
//  2. the camera's pose in the fixture frame from the reference markers on the
//     flat mirror (reference/markers.png, solvePnP on their corners);
//  3. the screen's pose from the flat mirror: the fringes decoded in
//     reference/ give, for every pixel, the screen point it sees in the
//     mirror, i.e. on the virtual (mirrored) screen behind the plane
//     z = reference.surface_z_mm; solvePnPRansac on those correspondences
//     gives the virtual screen, reflecting it back the screen;
//  4. the joint refinement of intrinsics, distortion, camera pose, screen pose
//     and the board poses over the ChArUco corners, points on the markers'
//     outer edges (a corner of a blurred square is pulled inwards; an edge
//     only moves by an offset the refinement estimates) and the reflected
//     screen points (joint_refinement.h). The markers fix where each camera
//     ray meets the fixture, which is what the slopes need most: 0.1 mm
//     there is ~90 urad on a 1100 mm sphere.
#include <filesystem>
#include <functional>
#include <string>

#include "anamorph/deflect/phase_options.h"
#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

struct CalibrateOptions {
  int min_views = 4;               // ChArUco views with enough corners
  int min_corners_per_view = 8;
  double corner_outlier_px = 0.4;  // ChArUco corners this far from the first fit are dropped (mis-refined)
  int correspondence_step = 2;     // use every n-th decoded pixel of the flat mirror
  int screen_rim_px = 3;           // ... but none within this many px of an undecoded one (the screen's edge)
  bool refine = true;              // false: the stepwise OpenCV result only
  PhaseOptions phase;
  std::function<void(const std::string&)> progress;
  void Check() const;
};

// What each stage used and its reprojection RMS (px).
struct CalibrationReport {
  int views_used = 0, corners_used = 0, corners_dropped = 0, markers_found = 0, edge_points = 0, screen_points = 0;
  // The stepwise start: ChArUco calibration, marker corners' PnP, reflected screen's PnP.
  double intrinsics_rms_px = 0, markers_rms_px = 0, screen_rms_px = 0;
  // The joint refinement, per term, and the marker edge offset it found (px, outwards of the black).
  double refined_charuco_rms_px = 0, refined_edge_rms_px = 0, refined_screen_rms_px = 0, edge_offset_px = 0;
  int refine_iterations = 0;
  double seconds = 0;  // wall time, for the record
};

// The report as JSON (counts, each stage's and each refined term's RMS in px,
// the edge offset, seconds), as `deflect calibrate` writes it to calibration.json.
std::string CalibrationReportJson(const CalibrationReport& report);

// Reads rig.json (its screen size, fringes, reference markers and board) and
// the photos, and returns the rig with the camera and screen calibrated.
// Throws anamorph::Error for too few usable views, missing markers, or bad photos.
Rig Calibrate(const std::filesystem::path& rig_folder, const CalibrateOptions& options, CalibrationReport* report = nullptr);

}  // namespace anamorph::deflect
