#pragma once
// The viewing zone (issue 15): the verification render from a grid of eye
// positions around the design eye. The sculpture stays as deformed for the
// design eye; each moved eye keeps the design camera's frame (same view
// direction, same up, look_at moved with the eye). Its intended view is the
// target seen directly from there, its physical view the deformed sculpture
// through the optics; Verify compares them as for the design eye.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/trace_path.h"
#include "anamorph/optics/viewing_zone_options.h"

namespace anamorph::optics {

// A point's view is "right" when both views see the sculpture and the
// median error is at most this (the 1 px of Verify's agreement).
constexpr double kZoneRightMedianPx = 1.0;

struct ZonePoint {
  Eigen::Vector3i index = Eigen::Vector3i::Zero();   // in the grid
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  // viewer frame: right, up, along the view
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();        // world, mm
  std::string inside;  // the closed optical element the eye is inside ("": none; then nothing is rendered)
  double agreement = 0, error_px_median = 0, error_px_p95 = 0, error_px_max = 0;
  int intended_pixels = 0, physical_pixels = 0, both_pixels = 0;
  bool Right() const { return inside.empty() && both_pixels > 0 && error_px_median <= kZoneRightMedianPx; }
};

// The connected set of right points around the design eye (the centre
// point; empty when it is not right itself), with its extent in the viewer
// frame: min and max offset of its points per axis.
struct ZoneRegion {
  int points = 0;
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero(), max_mm = Eigen::Vector3d::Zero();
};

// Where the artist marks the floor: the region of right points at the
// design eye height (the grid's middle vertical slice, 4-connected around
// the design eye), as its footprint on the floor plane z = floor_z_mm.
struct SweetSpot {
  int points = 0, of = 0;  // right points of the slice in the region, points of the slice
  double horizontal_min_mm = 0, horizontal_max_mm = 0;  // viewer frame, along the camera's right
  double depth_min_mm = 0, depth_max_mm = 0;            // viewer frame, along the view direction
  double width_mm = 0, depth_mm = 0;  // on the floor: the spans above projected on it
  Eigen::Vector3d centre_floor = Eigen::Vector3d::Zero();  // world: the region's centre straight below, on the floor
  double floor_z_mm = 0;
  bool floor_given = false;  // viewing_zone.floor_z_mm (else the lowest point of the optics and the sculpture)
};

struct ViewingZone {
  ViewingZoneGrid grid;
  int width = 0, height = 0;  // render size of every point
  Eigen::Vector3d right = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ(), forward = Eigen::Vector3d::UnitY();
  std::vector<ZonePoint> points;  // index (i, j, k) at i + nh (j + nv k)
  ZoneRegion region;
  SweetSpot sweet_spot;  // points == 0: the design eye itself is not right
  double seconds = 0;    // the whole grid
  const ZonePoint& At(int i, int j, int k) const { return points[i + grid.points.x() * (j + grid.points.y() * k)]; }
  const ZonePoint& Centre() const { return At(grid.points.x() / 2, grid.points.y() / 2, grid.points.z() / 2); }
};

// Every eye position of the grid, in the order of ViewingZone::points: the
// design camera moved by each offset (the render size is the spec's).
std::vector<CameraSpec> ZoneCameras(const ViewingZoneGrid& grid, const CameraSpec& design);

// Renders and verifies every point. The scenes are built once by the caller
// and shared by all points; `viewer` is the design camera with the zone's
// render size. `floor_z_mm` places the sweet spot.
ViewingZone EvaluateViewingZone(const OpticsScene& optics, const MeshScene& target_scene, const MeshScene& deformed_scene,
                                const mesh::TriMesh& target, const mesh::Faces& deformed_faces, const CameraSpec& viewer,
                                const TraceOptions& trace, const ViewingZoneGrid& grid, double floor_z_mm,
                                bool floor_given);

// The region and the sweet spot of points already verified (zone.points, grid and frame set).
ZoneRegion FindZoneRegion(const ViewingZone& zone);
SweetSpot FindSweetSpot(const ViewingZone& zone, double floor_z_mm);

}  // namespace anamorph::optics
