#pragma once
// Registration of partial scans of one mirror into the frame of the first.
// Mirrors are (nearly) symmetric, so registration relies on the fixture:
//  1. coarse: from reference markers when the scan shares at least 3 (not in
//     a line) with the scans placed before it (PointCloud::markers, e.g. read
//     with LoadMarkers); otherwise from the fixture: bench plane + clamp-ring
//     centre fix five degrees of freedom, and the rotation about the ring axis
//     is searched over the full circle by comparing height images of what
//     stands on the bench (ring, bolts, objects) on the region both scans see;
//  2. fine: PCL point-to-plane ICP against the scans placed so far, with a
//     shrinking correspondence distance;
//  3. joint: Gauss-Newton point-to-plane refinement of all poses at once,
//     with the shared markers as point-to-point terms (so markers also
//     constrain motions a symmetric surface leaves free).
// An alignment whose point-to-plane Hessian is (nearly) singular, or whose
// rotation search has no distinct optimum, is reported as degenerate and
// rejected with anamorph::Error. Every registration then passes a quality
// test: each scan must be linked to the first through pairs that share
// surface at the final poses AND whose rotation about the axis (the motion a
// dome and a plain ring leave free) is fixed by evidence of its own: shared
// markers, scans exported in one frame, fixture features both scans see and
// agree on, or a pose Hessian well conditioned enough for the surface alone.
// A scan without such a link is refused with the evidence of its best pair.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "anamorph/scan/fixture.h"
#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct RegistrationOptions {
  bool assume_aligned = false;      // scans already share a frame: skip the coarse step
  double voxel_mm = 3.0;            // downsampling used for registration
  int normal_neighbors = 16;        // k of the normal estimation
  std::vector<double> icp_distances_mm = {10, 4, 2};  // shrinking correspondence distances
  int icp_iterations = 12;          // per distance
  int joint_iterations = 5;
  double joint_distance_mm = 0.8;   // correspondence distance of the joint refinement
  double min_overlap = 0.03;        // fraction of a scan's points that must find a partner
  // Largest fraction of the fixture feature cells two scans both see that may
  // disagree at the final poses (true overlaps of the simulated fixture measure 0).
  double max_fixture_disagreement = 0.05;
  // Agreeing fixture feature cells (at the final poses, or in the rotation
  // search that placed the later scan) for the fixture to fix the rotation
  // about the axis.
  int min_fixture_cells = 10;
  // Smallest / largest eigenvalue of a scan's pose Hessian at which the
  // surfaces alone fix all six degrees of freedom (no fixture, marker or
  // one-frame evidence needed). A dome with a plain ring measures about 1e-3.
  double well_conditioned = 0.05;
  double min_constraint = 1e-3;     // smallest / largest eigenvalue of the pose Hessian
  double coarse_step_deg = 1.0;     // rotation search step (refined to step / 10)
  double height_cell_mm = 2.0;      // height-image cell of the rotation search
  double point_spacing_mm = 1.0;    // of the scans (sizes the polar cells of the ring-pattern search)
  double min_coarse_contrast = 1.1;  // runner-up / best score of the rotation search
  // Best / runner-up score at which the ring-pattern search alone places a
  // scan (a spurious match of scans that do not overlap scored 1.48, true
  // ones 7 and more); below it the height images of the fixture decide.
  double min_pattern_contrast = 2.0;
  double marker_sigma_mm = 0.05;    // precision of the scanner's marker centres (weights the marker terms)
  double marker_tolerance_mm = 1.0; // largest marker residual after the coarse marker fit
  int threads = 0;                  // worker threads (0: all cores); results do not depend on it
  void Check() const;
};

struct PairResidual {
  int i = 0, j = 0;
  int correspondences = 0;     // of scan i's points in scan j
  double overlap = 0;          // fraction of scan i's points with a partner in scan j
  double reverse_overlap = 0;  // fraction of scan j's points with a partner in scan i
  double rms_mm = 0;           // RMS point-to-plane distance
  int fixture_agree = 0;       // fixture feature cells seen by both scans, heights agreeing
  int fixture_disagree = 0;    // ... and not agreeing
  int markers = 0;             // reference markers both scans located
  double marker_rms_mm = 0;    // RMS distance between their two positions at the final poses
  bool links = false;          // passed the quality test (see RegisterScans)
  std::string evidence;        // what fixes its rotation about the axis: markers, one frame, fixture, surface
};

// Feature cells of a height-image comparison of two fixture point sets.
struct FixtureAgreement {
  int agree = 0, disagree = 0;
};

struct RegistrationSummary {
  std::vector<Eigen::Isometry3d> first_from_scan;  // pose of each scan in the first scan's frame
  std::vector<double> rms_mm;                      // per scan, against all others
  std::vector<double> constraint;                  // per scan: eigenvalue ratio of the pose Hessian
  std::vector<double> coarse_angle_deg;            // rotation found about the ring axis
  std::vector<double> coarse_contrast;             // runner-up / best score
  std::vector<int> coarse_matched;                 // fixture feature cells agreeing at the rotation found
  std::vector<std::string> coarse_method;          // "markers", "fixture", "bench", "aligned" or "none"
  std::vector<PairResidual> pairs;
  std::vector<std::string> warnings;
};

// scans: cleaned clouds, each in its own frame; fixtures: FindFixture of each.
RegistrationSummary RegisterScans(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures,
                                  const RegistrationOptions& options = {});

// Coarse step alone: rotation about the fixture Z axis that best maps `moving`
// onto `reference` (fixture points outside the ring opening, each in its
// fixture frame). The features are the flat height-image cells that stand out
// of the scan's rotationally symmetric profile (the median height at their
// radius: bench, flange, ring top); features of `moving` that land on
// reference cells of another height count against a rotation. Returns the
// angle (radians); *contrast is best / runner-up score (about 1: ambiguous)
// and *matched the number of agreeing cells. Throws if the scans share no
// feature.
double SearchRingRotation(const Points& reference, const Points& moving, const RegistrationOptions& options,
                          double* contrast, int* matched);

// Coarse step between scans that both see the clamp ring: the rotation about
// the ring axis that best matches what stands out around the mirror (bolts,
// blocks, objects), on a polar grid about the axis from the ring opening
// `inner_radius_mm` outwards, with cells of about ten points at
// `spacing_mm`. Same conventions, outputs and refusals as SearchRingRotation.
double SearchRingPattern(const Points& reference, const Points& moving, double inner_radius_mm, double spacing_mm,
                         const RegistrationOptions& options, double* contrast, int* matched);

// The same comparison at one pose: fixture points of two scans, both in one
// fixture frame, on height images of `cell_mm` cells; features of each are
// tested against the other's image.
FixtureAgreement CompareFixtures(const Points& a, const Points& b, double cell_mm);

}  // namespace anamorph::scan
