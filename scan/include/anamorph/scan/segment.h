#pragma once
// Scene segmentation without tuned sizes: every threshold is a multiple of
// the noise and point spacing measured on the scene itself.
//  1. noise: median out-of-plane spread of k-nearest-neighbour patches;
//     spacing: median nearest-neighbour distance;
//  2. planes (bench, clamp ring, sheet flange, clutter faces): RANSAC with an
//     inlier band of `plane_sigmas` noise sigmas, each the largest connected
//     part of its inliers, kept only if a quadric fitted to it bends by less
//     than the noise over its extent (a cap of the dome does not);
//  3. the mirror: the largest connected remainder that is not a plane;
//     clutter is what is left;
//  4. the rim: the flat clamp region is the plane the mirror touches most;
//     the axis is its normal; the rim circle is fitted to the outermost mirror
//     points per azimuth, and, where the mirror meets that plane, refined to
//     the intersection of the best-fit sphere with it.
// Every decision is recorded with its evidence in Segmentation::decisions.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct SegmentOptions {
  int sample = 150000;        // points analysed (a deterministic random subset); all are then labelled
  double plane_sigmas = 3.0;  // RANSAC inlier band, in measured noise sigmas
  int max_planes = 10;        // RANSAC rounds
  double min_plane_share = 0.003;  // planes holding fewer of the analysed points end the search
  double link_spacings = 4.0; // connectivity radius, in measured point spacings (random points need >= ~3)
  unsigned seed = 1;
  int threads = 0;            // 0: all cores
  void Check() const;
};

enum class PointClass : unsigned char { kMirror = 0, kPlane = 1, kClutter = 2 };

struct ScenePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;           // normal . p + offset = 0
  long long points = 0;        // of the analysed subset
  double bend_mm = 0;          // quadric sag over its extent (the flatness evidence)
  double extent_mm = 0;        // radius of its inliers about their centroid (95th percentile)
  long long mirror_contacts = 0;  // analysed mirror points within the link radius of it
  std::string role;            // "clamp" (the flat region at the rim), "bench" (lowest), "plane"
};

struct Segmentation {
  std::vector<PointClass> labels;  // one per input point
  std::vector<int> plane_of;       // plane index per input point (-1: not on a plane)
  std::vector<ScenePlane> planes;
  double noise_mm = 0, spacing_mm = 0, plane_band_mm = 0, link_mm = 0;  // spacing of the analysed subset
  double point_spacing_mm = 0;     // median nearest-neighbour distance of all points (estimated)
  // Spacing of the analysed points off the planes (among themselves), and the
  // link radius of the surfaces: link_spacings times the larger of it and
  // spacing_mm, so a mirror sampled more sparsely than the planes holds together.
  double surface_spacing_mm = 0, surface_link_mm = 0;
  long long mirror_points = 0, clutter_points = 0, plane_points = 0;
  // Rim: centre, axis (out of the mirror's reflective side) and radius.
  bool has_rim = false;
  Eigen::Vector3d rim_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double rim_radius_mm = 0;
  double rim_fit_rms_mm = 0;       // of the outermost-point circle fit
  double rim_boundary_radius_mm = 0;  // from the outermost points
  double rim_sphere_radius_mm = 0;    // sphere-plane intersection (0: the mirror does not meet the plane)
  std::string rim_method;          // "sphere-plane", "boundary" or "none"
  int clamp_plane = -1;            // index of the flat clamp region, -1: none
  int rim_plane = -1;              // the flat level the "sphere-plane" rim lies on (clamp plane or flange), -1: none
  double mirror_sphere_sigma_mm = 0;  // robust rms of the mirror about its best-fit sphere (0: not fitted)
  long long mirror_off_surface = 0;   // analysed points linked to the mirror but off that sphere (clutter)
  std::vector<std::string> decisions;  // what was decided, with the evidence
};

// P: the whole scene in one frame (registered scans or one fused scan), mm.
Segmentation SegmentScene(const Points& P, const SegmentOptions& options = {});

}  // namespace anamorph::scan
