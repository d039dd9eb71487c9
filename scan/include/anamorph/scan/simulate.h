#pragma once
// Virtual scanner: realistic partial scans of a mirror clamped in the press
// ring on a bench. Ground truth is analytic, so tests and users can measure
// what the pipeline recovers.
//
// Fixture frame: bench top at z = 0, +Z up, ring axis = Z. The clamp ring is
// a cylinder from r = aperture / 2 to ring_outer / 2, top at z = ring_height,
// with `bolts` cylindrical bolt heads on its top at irregular angles and
// `blocks` rectangular blocks (clamps, reference blocks) nearer the opening,
// at fixed irregular angles (0, 37, 101, 158, 199, 246, 290, 331, ... deg). The
// mirror surface spans the ring opening (with mirror_shape "rectangle", a
// rectangle inside it; the bench shows through the rest of the opening):
//   dome:   z = ring_height + sqrt(R^2 - r^2) - sqrt(R^2 - ra^2)    (convex, radius R)
//   saddle: z = ring_height + saddle_lift + (x^2 - y^2) / (2 R)
//   mesh:   the given mesh, its lowest point lifted to ring_height
// plus a polishing ripple ripple_amplitude * cos(2 pi r / ripple_period).
// Each scan sees an azimuth sector (scans * sector = 360 deg + overlap), has
// Gaussian noise, outliers, specular drop-out holes on the mirror, and is
// returned in its own scanner frame after a random rigid motion. Optional
// reference markers (flat stickers on the bench around the ring, ids "1",
// "2", ...) are exported with each scan that sees them, located with their
// own noise; they are drawn from a separate random stream, so adding them
// leaves the points unchanged.
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct SimulateOptions {
  std::string shape = "dome";        // "dome", "saddle" or "mesh" (then `mesh` is used)
  mesh::TriMesh mesh;                // mirror mesh for shape = "mesh" (mm, +Z reflective)
  double radius_mm = 1000;           // dome sphere radius / saddle curvature radius
  double saddle_lift_mm = 15;        // saddle centre height above the ring top
  double aperture_mm = 300;          // mirror aperture = ring inner diameter
  std::string mirror_shape = "round";  // "round" (fills the opening) or "rectangle"
  double mirror_width_mm = 240;      // rectangle side along its own x
  double mirror_depth_mm = 160;      // rectangle side along its own y
  double mirror_angle_deg = 0;       // rectangle x side from the fixture's x axis
  double ripple_amplitude_mm = 0.03; // polishing ripple
  double ripple_period_mm = 100;
  double ring_outer_mm = 440;        // clamp ring outer diameter
  double ring_height_mm = 25;        // mirror rim (and ring top) above the bench
  double flange_mm = 0;              // flat sheet flange at the rim height, from the rim to the ring
  double ring_step_mm = 0;           // ring top above the flange (0: flush with the rim)
  int bolts = 16;                    // bolt heads on the ring
  double bolt_diameter_mm = 16;
  double bolt_height_mm = 10;
  int blocks = 8;                    // clamping blocks / reference blocks on the ring top
  double block_height_mm = 6;        // each 30 mm long (tangential) by 14 mm wide
  double bench_size_mm = 700;        // square bench, side
  bool bench = true;                 // false: no bench in view (the ring stands on nothing scanned)
  bool fixture_in_every_view = false;  // every view sees the whole ring (flange, bolts, blocks), not only its sector
  int clutter = 0;                   // boxes (tools, blocks) standing on the bench beside the ring
  int scans = 3;
  double overlap = 0.3;              // fraction of each scan's sector shared with each neighbour
  int points_per_scan = 300000;      // approximate
  double noise_mm = 0.2;             // Gaussian, per coordinate (anisotropic: along the view ray)
  // Lateral / axial noise: 1 is isotropic; below 1 the noise lies mostly along
  // the ray from the scanner head (above the sector, looking at the centre).
  double noise_lateral_ratio = 1;
  double outlier_fraction = 0.02;
  int holes_per_scan = 6;            // specular drop-outs on the mirror
  double hole_radius_mm = 12;
  double max_rotation_deg = 20;      // random motion of each scan
  double max_translation_mm = 100;
  // >= 0: the motion is a spin about the fixture Z axis of up to this angle
  // (either way), then a tilt of up to max_rotation_deg about a random
  // horizontal axis, then a translation of up to max_translation_mm per axis.
  // < 0: a rotation of up to max_rotation_deg about a random axis.
  double max_spin_deg = -1;
  // "separate": each scan in its own scanner frame; "aligned": all scans in one
  // (moved) frame, as scanner software exports them; "fused": one cloud of
  // all views in that frame.
  std::string export_mode = "separate";
  int markers = 0;                   // reference markers on the bench
  double marker_noise_mm = 0.03;     // Gaussian, per coordinate, of the located centres
  double marker_dropout = 0.1;       // probability that a scan misses a marker it sees
  unsigned seed = 7;
  void Check() const;
};

struct SimulatedScans {
  std::vector<PointCloud> scans;                  // each in its own scanner frame
  std::vector<Eigen::Isometry3d> scan_from_fixture;
  std::vector<Marker> markers;                    // true marker centres, fixture frame
  // Ground truth in the fixture frame (shape dome/saddle; for meshes the
  // height is interpolated from the mesh).
  SimulateOptions options;
  bool OnMirror(double x, double y) const;  // inside the mirror's outline (fixture frame)
  double MirrorHeight(double x, double y) const;
  Eigen::Vector3d MirrorNormal(double x, double y) const;
  // Ground truth pose of scan i in the frame of scan 0.
  Eigen::Isometry3d FirstFromScan(int i) const { return scan_from_fixture[0] * scan_from_fixture[i].inverse(); }
};

SimulatedScans SimulateScans(const SimulateOptions& options);

// A scene drawn at random from wide ranges (scene_generator.cpp): aperture
// 250-1000 mm dome of sag 5-15 % of the aperture, rim 15-80 mm above a bench
// of random size (or no bench), ring 20-80 mm wide with a flange and a step,
// 4-12 bolts and blocks at irregular angles, 0-3 clutter boxes, 2-5 views with
// 15-40 % overlap, any spin, +-30 deg tilt, +-300 mm, noise 0.05-0.3 mm
// mostly along the view ray, 0-3 % outliers, drop-outs, a polishing ripple of
// 0.02-0.1 mm and 80-200 mm period, 100k-1M points a view (times `density`).
SimulateOptions RandomScene(unsigned seed, double density = 1.0);

// The scene of the issue that motivated RandomScene: a 1000 mm dome 120 mm
// high, 0.10 mm / 150 mm ripple, 0.2 mm noise along the view, 2 % outliers,
// six 30 mm drop-outs, bench 40 mm below the rim, flat clamp ring 5-60 mm
// outside the rim with 8 bolts, a clutter box, three 160 deg sectors.
// export_mode "separate" (moved by 5-20 deg, +-100 mm), "aligned" or "fused".
SimulateOptions UnseenScene(const std::string& export_mode, int points_per_view = 300000, unsigned seed = 12);

// Writes `scans` into `dir` (created if needed): scan_<i>.ply, with
// scan_<i>.markers.csv when the scene has markers, and truth.json (the
// shape, each file's point count and scan_from_fixture as a 4 x 4 row-major
// matrix, the radius, aperture, ripple and noise). Returns truth.json's text;
// `wrote(file, points)` is called after each scan.
std::string SaveSimulatedScans(const std::filesystem::path& dir, const SimulatedScans& scans,
                               const std::function<void(const std::filesystem::path&, std::size_t)>& wrote = {});

}  // namespace anamorph::scan
