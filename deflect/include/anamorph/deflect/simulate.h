#pragma once
// Virtual deflectometry rig: renders what a camera photographs of a mirror
// reflecting the fringe screen, by exact ray tracing: for every camera
// (sub-)pixel the ray is undistorted, intersected with the mirror mesh (a
// height field, interpolated vertex normals), reflected, and intersected with
// the screen plane, where the displayed code value is looked up. The screen
// emits (code / 255)^screen_gamma; the camera integrates its pixel
// (supersampling; sharp-edged prints with more, stratified sub-pixels),
// blurs (defocus), applies its response DN = 255 (exposure E +
// ambient)^camera_gamma, adds Gaussian read noise and quantises to 8 bits.
//
// Written into RIG/:
//   rig.json, true_rig.json    the true rig (rig.json is replaced by `deflect calibrate`)
//   measure/*.png              the mirror under test: black, white, fringes
//   reference/*.png            a flat reference mirror with ArUco markers at the
//                              mirror's place: markers.png (room light), the same
//                              fringes, and the grey levels for the response curve
//   charuco/view_NN.png        ChArUco board views for the intrinsics
//   simulation.json            the options used and each view's true camera_from_board
#include <filesystem>
#include <functional>
#include <string>

#include "anamorph/deflect/rig.h"
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::deflect {

struct SimulateOptions {
  Camera camera = DefaultCamera();
  Eigen::Vector3d camera_position_mm = Eigen::Vector3d(-180, 0, 1250);  // for a 1000 mm, 120 mm deep dome
  Eigen::Vector3d look_at_mm = Eigen::Vector3d(0, 0, 40);
  double screen_z_mm = 1280;       // screen plane height (facing down), centred on the reflections
  Screen screen;                   // size and pitch (its pose is placed by the simulator)
  FringeSpec fringes;
  double reflectance = 0.9;        // mirror (both the one under test and the reference)
  double exposure = 0.95;          // camera: linear signal of a white screen seen directly
  double ambient = 0.01;           // stray light (linear, all pixels)
  double room_light = 0.7;         // illumination of printed markers / ChArUco board
  double screen_gamma = 2.2;       // display: luminance = (code / 255)^gamma
  double camera_gamma = 0.8;       // camera response exponent
  double blur_sigma_px = 0.8;      // defocus (Gaussian); 0 = sharp
  double noise_dn = 1.5;           // read noise, 8-bit DN (1 sigma)
  int supersample = 2;             // per axis, pixel integration (the fringes are smooth)
  int print_supersample = 6;       // per axis, for the sharp-edged prints (ChArUco views, markers.png)
  static constexpr int kMaxCharucoViews = 20;
  int charuco_views = 20;          // <= kMaxCharucoViews, spread over the frame
  double reference_size_mm = 700;  // the square flat reference mirror
  double marker_mm = 100;          // reference markers (one at each corner of the flat mirror, on white paper a quarter wider each side)
  unsigned seed = 1;
  std::function<void(const std::string&)> progress;
  void Check() const;

  static Camera DefaultCamera();
};

// Throws anamorph::Error on bad options or a mirror that is not a height field;
// writes nothing then.
void Simulate(const mesh::TriMesh& mirror, const std::filesystem::path& rig_folder, const SimulateOptions& options);

// The rig the simulator would build for `mirror` (camera aimed, screen placed).
Rig SimulatedRig(const mesh::TriMesh& mirror, const SimulateOptions& options);

}  // namespace anamorph::deflect
