#pragma once
// The whole `anamorph scan` pipeline: import, crop, clean, find the fixture,
// register, segment the mirror, fit, mesh, report.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/scan/clean.h"
#include "anamorph/scan/fit.h"
#include "anamorph/scan/fixture.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/mirror_mesh.h"
#include "anamorph/scan/register.h"
#include "anamorph/scan/segment.h"

namespace anamorph::scan {

struct ScanOptions {
  ImportOptions import;
  // RunScan only: reference-marker files (markers.h format), one per input
  // scan in the same order ("" or "-": that scan has none); empty: no markers.
  std::vector<std::filesystem::path> marker_files;
  CropOptions crop;                  // per scan, in its own frame
  bool remove_outliers = true;
  OutlierOptions outliers;
  double voxel_mm = 0;               // > 0: downsample each cleaned scan
  FixtureOptions fixture;
  bool remove_bench = true;          // kept for the command line; segmentation drops every plane
  SegmentOptions segment;            // planes, mirror, clutter and rim (segment.h)
  double die_diameter_mm = 0;        // > 0: mirror = this circle about the rim axis
  double aperture_diameter_mm = 0;   // > 0: polished aperture for the fit and mesh
  double edge_margin_mm = 3;         // dropped inside the rim before fitting
  // The mirror check after the fit (a model failing it is refused, never written):
  double max_fit_noise_ratio = 4;    // fit rms <= this times the measured noise (one smooth surface)
  double max_axis_tilt_deg = 45;     // model normal at the centre within this of the clamp-plane axis
  // A round mirror whose best-fit sphere bulges towards the bench (concave
  // seen from the scanner) with R below this times the rim radius is refused
  // as upside down (0: off).
  double convexity_radius_ratio = 20;
  double min_rim_coverage = 0.6;     // share of the rim's disk the mirror points must cover
  // Largest slope standard error of the fit (RMS over the aperture, from the
  // coefficient covariance) a model may have; 0: no limit. On the seeded
  // scenes the mean normal error measured 0.5-1 times this figure, so a model
  // is refused where the points cannot give about 0.05 deg normals (sparse or
  // noisy scans). 0.08: the Legendre basis of a rectangle reads higher at its
  // corners (0.061 deg for the default rectangular saddle, 0.030 deg measured).
  double max_slope_error_deg = 0.08;
  RegistrationOptions registration;
  FitOptions fit;
  MirrorMeshOptions mesh;
  std::string reference;             // optional reference surface (mesh file), compared after best rigid fit
  // Worker threads of every step (0: all cores); overrides registration.threads
  // and fit.threads. Results do not depend on it.
  int threads = 0;
  std::function<void(const std::string&)> progress;  // optional progress lines
  void Check() const;
};

struct StepCount {
  std::string step;
  long long points = 0;
};

struct ScanResult {
  SurfaceModel model;
  FitSummary fit;
  RegistrationSummary registration;
  Segmentation segmentation;          // labels dropped (see scene_preview)
  double fit_radius_mm = 0;           // mirror points kept within this distance of the rim axis (0: all)
  // No rim was found and the die circle was placed about the first scan's
  // fixture (its bench plane and ring), which is kept here.
  bool die_circle_about_fixture = false;
  Fixture fixture;
  Points scene_preview;               // up to 200k scene points (first scan's frame) ...
  std::vector<PointClass> scene_preview_class;  // ... and their classes
  mesh::TriMesh mirror;               // output mesh with analytic normals
  Points mirror_points;               // registered mirror points (first scan's frame)
  long long points_in = 0;
  long long points_used = 0;
  std::vector<StepCount> counts;      // after each step, summed over scans
  std::vector<std::pair<std::string, double>> seconds;  // time per step
  std::vector<std::string> warnings;
  int threads = 1;                    // worker threads used
  // Reference comparison (when ScanOptions::reference is set).
  bool has_reference = false;
  double reference_rms_mm = 0, reference_pv_mm = 0;
  Points reference_points;            // reference vertices in the mirror frame after alignment
  Eigen::VectorXd reference_deviation;  // reference minus fit, mm, per reference point
};

// Runs every step on clouds already in memory (nothing is written).
ScanResult ProcessScans(std::vector<PointCloud> scans, const ScanOptions& options);

// Loads the files (and ScanOptions::marker_files), runs ProcessScans, writes
// DIR/mirror.ply, DIR/summary.json, DIR/deviation.png (and
// DIR/reference_deviation.png with a reference). The files are written into a
// staging folder beside DIR and moved in only after every step succeeded: on
// failure nothing is created or changed.
ScanResult RunScan(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out_dir,
                   const ScanOptions& options);

// Writes the RunScan outputs of a result into the existing folder `dir`.
void WriteScanOutputs(const std::filesystem::path& dir, const ScanResult& result, const std::vector<std::string>& inputs,
                      const ScanOptions& options);

// The summary document (JSON text) of a result.
std::string SummaryJson(const ScanResult& result, const std::vector<std::string>& inputs, const ScanOptions& options);

// Scene points seen along the rim axis, coloured by class (segmentation.png).
void WriteSegmentationMap(const std::filesystem::path& path, const ScanResult& result);

// Deviation map of the points against the fit (colour PNG, mm scale bar).
void WriteDeviationMap(const std::filesystem::path& path, const SurfaceModel& model, const Points& mirror_frame_xy_dev,
                       const std::string& title);

}  // namespace anamorph::scan
