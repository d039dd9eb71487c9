#pragma once
// Photo sets of a speckled dome on a clamp ring with ArUco markers, rendered
// for the photogrammetry tests and benchmark: linear radiance (Lambert),
// supersampled and optionally blurred (the optics), then the camera's tone
// curve (sRGB or linear), noise and 8-bit quantisation. Parameters are drawn
// from wide ranges per seed (RandomPhotoScene), not tuned to the detector.
#include <Eigen/Geometry>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace anamorph::scan::test {

struct PhotoScene {
  double radius_mm = 1101.67;    // dome sphere radius
  double rim_radius_mm = 500;    // dome rim = ring opening
  double ring_width_mm = 120;    // clamp ring (z = 0), markers on it
  double bench_drop_mm = 40;     // bench below the ring top; 0: no bench
  double bench_density = 1;      // share of the bench covered by speckle (sparse benches < 0.3)
  double speckle_mm = 2.5;       // speckle blob size
  double speckle_contrast = 0.7;
  int markers = 8;               // ArUco 4X4_50, ids 0..markers-1
  double marker_mm = 40;
  int views = 16;
  int width = 1600, height = 1200;
  double focal_px = 1600;
  double min_elevation_deg = 35, max_elevation_deg = 70;
  bool srgb = true;              // tone curve: sRGB, or linear
  double blur_px = 0.3;          // Gaussian optics blur (sigma) in linear light
  double noise_dn = 1.0;         // sensor noise (sigma, 8-bit steps)
  unsigned seed = 1;
};

// A scene drawn from wide ranges: rim radius 150-500 mm, sag 5-15 % of the
// aperture, 4-12 markers 22-40 px across, bench 0-80 mm below (density
// 0.15-1), speckle, blur, noise, focal length and elevations at random; tone
// curve sRGB or linear at random. `views` and `width` are given (the test's
// budget); the height is 3/4 of the width.
PhotoScene RandomPhotoScene(unsigned seed, int views, int width);

struct RenderedPhotos {
  std::vector<std::string> names;                    // PNG files in the folder
  std::vector<Eigen::Isometry3d> camera_from_world;  // true poses (pinhole, principal point at the centre)
  std::vector<std::array<Eigen::Vector3d, 4>> marker_corners;  // world, ArUco corner order
  std::vector<int> marker_ids;                                 // their ArUco ids
};

// Writes view_NN.png into `dir` (created).
RenderedPhotos RenderPhotoScene(const PhotoScene& scene, const std::filesystem::path& dir);

std::string Describe(const PhotoScene& scene);

// A COLMAP text model of the true cameras and of points sampled on the dome
// (dome_points), 6000 on the ring and 9000 times the density on the bench, in units of `mm_per_unit` mm, as a
// perfect reconstruction would give.
void WriteTrueModel(const PhotoScene& scene, const RenderedPhotos& photos, const std::filesystem::path& dir,
                    double mm_per_unit, int dome_points = 15000);

}  // namespace anamorph::scan::test
