#pragma once
// Rig calibration from photos, in three steps:
//  1. intrinsics and distortion from the ChArUco views (charuco/*.png,
//     OpenCV aruco's calibrateCameraCharuco);
//  2. the camera's pose in the fixture frame from the reference markers on the
//     flat mirror (reference/markers.png, solvePnP on their corners);
//  3. the screen's pose from the flat mirror: the fringes decoded in
//     reference/ give, for every pixel, the screen point it sees in the
//     mirror, i.e. on the virtual (mirrored) screen behind the plane
//     z = reference.surface_z_mm. solvePnP on those dense correspondences
//     gives the virtual screen; reflecting it back gives the screen.
#include <filesystem>
#include <functional>
#include <string>

#include "anamorph/deflect/phase_options.h"
#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

struct CalibrateOptions {
  int min_views = 4;             // ChArUco views with enough corners
  int min_corners_per_view = 8;
  int correspondence_step = 2;   // use every n-th decoded pixel for the screen pose
  PhaseOptions phase;
  std::function<void(const std::string&)> progress;
  void Check() const;
};

// What each stage of the calibration used, and its reprojection RMS (px).
struct CalibrationReport {
  int views_used = 0, markers_found = 0, screen_points = 0;
  double intrinsics_rms_px = 0, markers_rms_px = 0, screen_rms_px = 0;
};

// Reads rig.json (its screen size, fringes, reference markers and board) and
// the photos, and returns the rig with the camera and screen calibrated.
// Throws anamorph::Error for too few usable views, missing markers, or bad photos.
Rig Calibrate(const std::filesystem::path& rig_folder, const CalibrateOptions& options, CalibrationReport* report = nullptr);

}  // namespace anamorph::deflect
