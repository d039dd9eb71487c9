#pragma once
// Photogrammetry input: runs the COLMAP program (feature extraction, exhaustive
// matching, sparse mapping; no dense stereo without CUDA), imports its model
// (text or binary), and gives it metric scale from ArUco markers of known size
// (OpenCV aruco, triangulated with the COLMAP poses) or from the die diameter.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct PhotoOptions {
  std::string colmap_executable;      // default: the colmap found at build time, else "colmap" on PATH
  std::string camera_model = "SIMPLE_RADIAL";  // COLMAP camera model
  std::string camera_params;          // known intrinsics (COLMAP order, comma separated); fixed in bundle adjustment
  double marker_size_mm = 40;         // ArUco marker side; 0: scale from die_diameter_mm
  std::string dictionary = "4X4_50";  // ArUco dictionary: 4X4_50, 5X5_100, 6X6_250
  double die_diameter_mm = 0;         // scale fallback: the dome's rim diameter
  std::function<void(const std::string&)> progress;
  void Check() const;
};

struct ColmapCamera {
  int id = 0;
  std::string model;
  int width = 0, height = 0;
  std::vector<double> params;
};

struct ColmapImage {
  int id = 0, camera_id = 0;
  std::string name;
  Eigen::Isometry3d camera_from_world = Eigen::Isometry3d::Identity();  // images.txt pose (world-to-camera)
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  Points points;           // model units
  Eigen::VectorXd errors;  // reprojection error per point, px
};

// Reads cameras/images/points3D as .txt or .bin from `dir` (or its sparse/0).
// Throws anamorph::Error naming the folder if there is no model.
ColmapModel LoadColmapModel(const std::filesystem::path& dir);

// Undistorted normalised image coordinates of a pixel.
Eigen::Vector2d NormalisedPoint(const ColmapCamera& camera, const Eigen::Vector2d& pixel);

struct PhotoResult {
  PointCloud cloud;                  // mm
  double mm_per_unit = 1;            // scale applied to the COLMAP model
  std::string scale_source;          // "aruco" or "die diameter"
  int images = 0, images_registered = 0;
  int markers = 0;                   // markers triangulated
  double marker_side_spread = 0;     // relative std of the triangulated marker sides
  ColmapModel model;
};

// Runs COLMAP on the images into `workspace` (database, sparse model) and imports the result.
PhotoResult ReconstructPhotos(const std::filesystem::path& images, const std::filesystem::path& workspace,
                              const PhotoOptions& options);

// Imports an existing COLMAP model and scales it (markers are detected in `images`).
PhotoResult ImportPhotoModel(const std::filesystem::path& model_dir, const std::filesystem::path& images,
                             const PhotoOptions& options);

struct PhotoScanResult {
  PhotoResult photos;
  ScanResult scan;
};

// `anamorph scan photos`: ReconstructPhotos (or ImportPhotoModel when
// model_dir is not empty), then ProcessScans on the scaled cloud; writes the
// RunScan outputs plus DIR/photo_points.ply and DIR/colmap (the workspace),
// all only after every step succeeded: on failure nothing is created or
// changed (the workspace lives in a staging folder beside DIR until then).
PhotoScanResult RunPhotoScan(const std::filesystem::path& images, const std::filesystem::path& model_dir,
                             const std::filesystem::path& out_dir, const PhotoOptions& photo_options,
                             const ScanOptions& scan_options);

}  // namespace anamorph::scan
