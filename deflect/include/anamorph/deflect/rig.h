#pragma once
// The deflectometry rig: a camera and a screen above the mirror, a flat
// reference mirror with markers for the screen pose, and the fringe sequence.
// Stored as rig.json (units: mm, px; angles in degrees). The world frame is
// the mirror's fixture frame: +Z up, the mirror a height field z = h(x, y)
// with its reflective side towards +Z, the same frame as the height prior.
//
// Camera: OpenCV pinhole with Brown distortion (k1, k2, p1, p2, k3); camera
// frame x right, y down, z forward. Screen frame: x along pixel columns, y
// along pixel rows, origin at the outer corner of pixel (0, 0), z = x cross y;
// it emits towards -z.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anamorph::deflect {

struct Camera {
  int width = 640, height = 512;  // px
  double fx = 520, fy = 520, cx = 319.5, cy = 255.5;  // px
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // OpenCV distortion
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  void Check() const;

  Eigen::Vector3d Center() const { return world_from_camera.translation(); }
  // Unit world ray through pixel (u, v) (pixel centres at integers), distortion undone.
  Eigen::Vector3d Ray(double u, double v) const;
  std::vector<Eigen::Vector3d> Rays(const std::vector<Eigen::Vector2d>& pixels) const;  // batch of Ray()
  // Pixel of a world point in front of the camera (distortion applied); nullopt behind it.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& world) const;
};

struct Screen {
  int width_px = 3840, height_px = 2160;
  double pitch_mm = 0.1816;  // pixel pitch (a 32-inch 4K monitor, 697 x 392 mm)
  Eigen::Isometry3d world_from_screen = Eigen::Isometry3d::Identity();
  void Check() const;

  double WidthMm() const { return width_px * pitch_mm; }
  double HeightMm() const { return height_px * pitch_mm; }
  // Where a ray meets the screen's emitting side: screen (x, y) in mm, nullopt if it misses.
  std::optional<Eigen::Vector2d> Hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  Eigen::Vector3d World(const Eigen::Vector2d& screen_mm) const {
    return world_from_screen * Eigen::Vector3d(screen_mm.x(), screen_mm.y(), 0);
  }
};

// Phase-shifted sinusoidal fringes in both screen directions, periods from the
// coarsest (one period wider than the screen: absolute phase) to the finest.
struct FringeSpec {
  std::vector<double> periods_px = {4096, 384, 48};
  int shifts = 4;  // phase steps per period, 2 pi / shifts apart
  void Check(const Screen& screen) const;
};

// Printed ArUco markers on the flat reference mirror (or its frame), corners
// in the world frame, in OpenCV order (top-left, top-right, bottom-right,
// bottom-left as printed).
struct Marker {
  int id = 0;
  std::vector<Eigen::Vector3d> corners;  // 4
};

struct ReferenceMirror {
  double surface_z_mm = 0;  // the flat mirror's surface lies in the plane z = this
  std::string dictionary = "DICT_5X5_100";
  std::vector<Marker> markers;
  void Check() const;
};

struct CharucoSpec {
  int squares_x = 7, squares_y = 5;
  double square_mm = 80, marker_mm = 60;
  std::string dictionary = "DICT_5X5_100";
  int first_id = 20;  // marker ids: first_id, first_id + 1, ... (clear of the reference markers)
  void Check() const;
};

struct Rig {
  std::string source = "template";  // "template", "simulated truth" or "calibrated"
  bool calibrated = false;           // camera and screen poses are known
  Camera camera;
  Screen screen;
  FringeSpec fringes;
  // Shown while the flat reference mirror is in place: the screen is seen
  // twice as far away and unmagnified, so its fringes must be coarser.
  FringeSpec reference_fringes{{4096, 1024, 256}, 4};
  ReferenceMirror reference;
  CharucoSpec charuco;
  std::vector<int> grey_levels = {0, 32, 64, 96, 128, 160, 192, 224, 255};  // response-curve images
  double calibration_rms_px = 0;  // ChArUco reprojection RMS, when calibrated
  void Check() const;
};

// Throws anamorph::Error naming the file and field on a missing file, bad JSON,
// unknown key or invalid value.
Rig LoadRig(const std::filesystem::path& path);
void SaveRig(const std::filesystem::path& path, const Rig& rig);  // atomically

// Reflection of direction d at unit normal n.
inline Eigen::Vector3d Reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& n) { return d - 2 * d.dot(n) * n; }

}  // namespace anamorph::deflect
