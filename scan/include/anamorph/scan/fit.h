#pragma once
// One global smooth model of the mirror from its (registered, cleaned) points:
// a best-fit sphere or conic (algebraic start, then geometric refinement with
// a robust Cauchy loss in Ceres) plus a residual height field over the
// aperture (aperture.h: disk or rectangle) - Zernike terms for a disk,
// tensor-product Legendre terms for a rectangle - whose order is chosen by
// K-fold cross-validation, so a polishing ripple is kept and noise is not.
// Mirrors that fold over in the least-variance frame are fitted in a better
// frame, or, failing that, on their single-valued part, with a warning
// (height_field.h).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "anamorph/scan/point_cloud.h"
#include "anamorph/scan/surface_model.h"

namespace anamorph::scan {

struct FitOptions {
  std::string model = "sphere";   // base surface: "sphere" or "conic"
  std::string aperture = "auto";  // "auto" (from the footprint), "round" (Zernike) or "rectangle" (Legendre)
  int max_order = 20;             // largest residual order tried by cross-validation (-1: base only)
  int min_order = 2;              // smallest order tried
  int folds = 5;                  // cross-validation folds
  int max_points = 200000;        // random subset used for the fit (all if fewer)
  double robust_scale_mm = 0.5;   // Cauchy loss scale of the base fit
  double outlier_sigmas = 4.0;    // residuals beyond this many robust sigmas are dropped
  double aperture_radius_mm = 0;  // round aperture radius; 0: from the data (99.9th percentile of the radius)
  // Frame hint: the mirror's +Z is the side of its normal plane facing `up`
  // (world frame). Default: +Z of the input.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Aperture centre hint in the world frame (e.g. the clamp-ring centre); NaN: centroid.
  Eigen::Vector3d aperture_center = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Share of the aperture cells that may hold several heights (height_field.h)
  // before the fallback frame search.
  double max_folded_fraction = 0.02;
  // Central share of the aperture (by area) over which the normal error is
  // predicted (FitSummary::normal_error_predicted_deg), as the figures count it.
  double figure_area_share = 0.95;
  unsigned seed = 1;
  int threads = 0;                // Ceres threads of the base fit (0: all cores)
  void Check() const;
};

struct FitSummary {
  std::string model;               // "sphere" or "conic"
  int points_used = 0;             // inliers in the final fit
  int points_rejected = 0;         // dropped as outliers
  double base_rms_mm = 0;          // RMS residual of the base surface alone
  double rms_mm = 0;               // RMS residual of the full model (inliers)
  double sphere_radius_mm = 0;     // best-fit sphere (vertex sphere of the base)
  Eigen::Vector3d sphere_center_mm = Eigen::Vector3d::Zero();  // world frame
  double focal_length_mm = 0;      // R / 2
  double conic_constant = 0;
  std::string aperture = "round";  // "round" or "rectangle"
  std::string basis = "zernike";    // residual basis: "zernike" (round) or "legendre" (rectangle)
  double aperture_diameter_mm = 0;  // round: diameter; rectangle: diagonal
  Eigen::Vector2d aperture_size_mm = Eigen::Vector2d::Zero();  // rectangle sides (round: diameter twice)
  double aperture_angle_deg = 0;    // rectangle: its first side from the mirror frame's x axis
  double disk_coverage = 0, rect_coverage = 0;  // aperture.h
  int residual_order = -1;          // chosen order
  std::vector<double> cv_rms_mm;    // cross-validated RMS per order tried
  std::vector<int> cv_orders;
  double slope_error_mrad = 0;      // RMS slope standard error of the model over the aperture
  // Mean angle by which noise alone tilts the model's normals over the
  // central `figure_area_share` of the aperture (by area), from the same
  // covariance: sqrt(pi/4 trace) of each point's 2x2 slope covariance (exact
  // for isotropic errors), averaged. The figures are measured on this region.
  double normal_error_predicted_deg = 0;
  double max_slope_deg = 0;         // steepest model slope in the aperture
  double folded_fraction = 0;       // cells holding several heights in the fit frame (height_field.h)
  double frame_tilt_deg = 0;        // fit axis from the least-variance axis (> 0: fallback frame)
  int points_folded = 0;            // left out: in folded cells when no frame is a height field
  bool height_field = true;         // false: no frame tried is one; the single-valued part was fitted
  std::vector<std::string> warnings;
};

// Throws anamorph::Error for fewer than 50 points or invalid options.
SurfaceModel FitSurface(const Points& world_points, const FitOptions& options, FitSummary* summary = nullptr);

// Signed residuals (point height minus model height, along the mirror frame's
// Z) of world points; NaN for points outside the aperture (disk or rectangle).
Eigen::VectorXd Residuals(const SurfaceModel& model, const Points& world_points);

}  // namespace anamorph::scan
