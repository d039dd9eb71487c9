#pragma once
// Photogrammetry input: runs the COLMAP program (feature extraction, matching,
// sparse mapping; no dense stereo without CUDA), imports its model (text or
// binary), and gives it metric scale from ArUco markers of known size (corners
// refined on the marker edges, triangulated with the COLMAP cameras) or from
// the die diameter.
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
  // Matching: exhaustive (every pair), sequential (neighbours in file-name
  // order, for a walk around the piece) or vocab_tree (needs vocab_tree_file).
  std::string matcher = "exhaustive";
  int sequential_overlap = 6;         // sequential: images matched on each side
  std::string vocab_tree_file;
  // Feature extraction: photos are scaled so the longer side is at most
  // this (px), and keep at most max_features SIFT features each. The defaults
  // keep 16 photos of 1600 x 1200 within two minutes on two CPU cores.
  int max_image_size = 1600;
  int max_features = 3000;
  bool upsample = false;              // detect on photos doubled in size too (COLMAP's default; 3-4x slower)
  int threads = 0;                    // COLMAP threads; 0: all cores
  double marker_size_mm = 40;         // ArUco marker side; 0: scale from die_diameter_mm
  std::string dictionary = "4X4_50";  // ArUco dictionary: 4X4_50, 5X5_100, 6X6_250
  double die_diameter_mm = 0;         // scale fallback: the dome's rim diameter
  // Model points whose reprojection error is above this times the model's
  // median are dropped: loose points fragment a sparse dome (on the scene of
  // issue 20, mean error 0.27 px, limits of 1 px and more did; 0.5-0.7 px not).
  double max_point_error = 2.5;
  // The segmentation's link radius in point spacings for the photo cloud:
  // COLMAP's points cluster on the texture, and at the scanner's 4 the dome
  // of issue 20's scene fell into some 2100 parts in 2 of 6 COLMAP runs (5 and
  // more held it together).
  double link_spacings = 6;
  int min_markers = 3;                // fewer markers seen in two views: refused
  // The marker scale's relative standard error above this is refused (the
  // mirror would be that far off in size): more markers or closer photos.
  double max_scale_error = 0.001;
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

// One ArUco marker triangulated from the COLMAP cameras.
struct PhotoMarker {
  int id = 0;
  int views = 0;                     // images it was found in
  double side_mm = 0;                // mean of its four sides after scaling
  double side_residual = 0;          // (side / marker_size - 1) of its mean side
  double reprojection_px = 0;        // RMS reprojection error of its corners
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // in the scaled cloud's frame
  bool used = false;                 // false: rejected as an outlier
};

struct PhotoResult {
  PointCloud cloud;                  // mm
  double mm_per_unit = 1;            // scale applied to the COLMAP model
  double mm_per_unit_error = 0;      // its standard error (1 sigma) over the markers used
  std::string scale_source;          // "aruco" or "die diameter"
  int images = 0, images_registered = 0;
  int markers = 0;                   // markers used for the scale
  double marker_side_spread = 0;     // relative std of the sides of the markers used
  std::vector<PhotoMarker> marker_list;
  std::vector<std::pair<std::string, double>> seconds;  // COLMAP steps (extraction, matching, mapping)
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
// model_dir is not empty), then ProcessScans on the scaled cloud, then
// CheckPhotoScan; writes the RunScan outputs (summary.json with a "photos"
// section: the scale, its error, the markers, the COLMAP timings) plus
// DIR/photo_points.ply and DIR/colmap (the workspace), all only after every
// step succeeded: on failure nothing is created or changed (the workspace
// lives in a staging folder beside DIR until then).
PhotoScanResult RunPhotoScan(const std::filesystem::path& images, const std::filesystem::path& model_dir,
                             const std::filesystem::path& out_dir, const PhotoOptions& photo_options,
                             const ScanOptions& scan_options);

// Refuses (anamorph::Error saying what is missing and what to do) a mirror
// the evidence does not support: a fitted aperture reaching past the markers
// on the clamp ring or its centre off their circle, an aperture far from the
// die diameter when one is given, model slopes above 60 deg.
void CheckPhotoScan(const PhotoResult& photos, const ScanResult& scan, const ScanOptions& options);

// The "photos" section of summary.json (JSON text).
std::string PhotoSummaryJson(const PhotoResult& photos, const PhotoOptions& options);

}  // namespace anamorph::scan
