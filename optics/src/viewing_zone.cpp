#include "anamorph/optics/viewing_zone.h"

#include <chrono>

#include "anamorph/optics/render.h"
#include "anamorph/optics/verification.h"

namespace anamorph::optics {

std::vector<CameraSpec> ZoneCameras(const ViewingZoneGrid& grid, const CameraSpec& design) {
  const Camera camera(design);
  std::vector<CameraSpec> cameras;
  cameras.reserve(grid.Count());
  for (int k = 0; k < grid.points.z(); ++k) {
    for (int j = 0; j < grid.points.y(); ++j) {
      for (int i = 0; i < grid.points.x(); ++i) {
        const Eigen::Vector3d o = grid.Offset(i, j, k);
        const Eigen::Vector3d move = o.x() * camera.right() + o.y() * camera.up() + o.z() * camera.forward();
        CameraSpec spec = design;
        // The same frame: eye and look_at move together (the centre stays the design camera, bit for bit).
        spec.eye = design.eye + move;
        spec.look_at = design.look_at + move;
        cameras.push_back(spec);
      }
    }
  }
  return cameras;
}

ViewingZone EvaluateViewingZone(const OpticsScene& optics, const MeshScene& target_scene, const MeshScene& deformed_scene,
                                const mesh::TriMesh& target, const mesh::Faces& deformed_faces, const CameraSpec& viewer,
                                const TraceOptions& trace, const ViewingZoneGrid& grid, double floor_z_mm,
                                bool floor_given) {
  grid.Check("viewing_zone");
  const auto t0 = std::chrono::steady_clock::now();
  ViewingZone zone;
  zone.grid = grid;
  zone.width = viewer.width;
  zone.height = viewer.height;
  const Camera design(viewer);
  zone.right = design.right();
  zone.up = design.up();
  zone.forward = design.forward();
  const std::vector<CameraSpec> cameras = ZoneCameras(grid, viewer);
  // Points one after another: each render is parallel over its tiles already.
  for (int n = 0; n < static_cast<int>(cameras.size()); ++n) {
    ZonePoint p;
    p.index = Eigen::Vector3i(n % grid.points.x(), (n / grid.points.x()) % grid.points.y(),
                              n / (grid.points.x() * grid.points.y()));
    p.offset_mm = grid.Offset(p.index.x(), p.index.y(), p.index.z());
    p.eye = cameras[n].eye;
    for (int e = 0; e < static_cast<int>(optics.elements().size()); ++e) {
      if (optics.elements()[e].closed && optics.Inside(e, p.eye)) {
        p.inside = optics.elements()[e].name;
        break;
      }
    }
    if (p.inside.empty()) {
      const Camera camera(cameras[n]);
      const ViewBuffer intended = RenderIntended(target_scene, camera);
      const ViewBuffer physical = RenderPhysical(optics, deformed_scene, camera, trace);
      const VerificationStats s = Verify(target, deformed_faces, intended, physical, camera);
      p.agreement = s.agreement;
      p.error_px_median = s.error_px_median;
      p.error_px_p95 = s.error_px_p95;
      p.error_px_max = s.error_px_max;
      p.intended_pixels = s.intended_pixels;
      p.physical_pixels = s.physical_pixels;
      p.both_pixels = s.both_pixels;
    }
    zone.points.push_back(p);
  }
  zone.region = FindZoneRegion(zone);
  zone.sweet_spot = FindSweetSpot(zone, floor_z_mm);
  zone.sweet_spot.floor_given = floor_given;
  zone.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return zone;
}

}  // namespace anamorph::optics
