#pragma once
// How right a deformation is: a physical-view pixel names a point of the
// target (same face and barycentric coordinates, since the deformed mesh has
// the target's topology); its projection should fall on that pixel.
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/render.h"

namespace anamorph::optics {

struct VerificationStats {
  int width = 0, height = 0;
  int intended_pixels = 0, physical_pixels = 0, both_pixels = 0, union_pixels = 0, agreeing_pixels = 0;
  double agreement = 0;  // agreeing / union: both see the sculpture within 1 px
  double error_px_median = 0, error_px_p95 = 0, error_px_max = 0;  // over `both` pixels
  std::vector<float> error_px;  // per pixel; NaN where not both views see the sculpture
};

// `target` is the target sculpture in the world frame; faces of `physical`
// index the deformed mesh, whose faces are the target's (possibly with two
// corners swapped by the orientation fix, which `deformed_faces` records).
VerificationStats Verify(const mesh::TriMesh& target, const mesh::Faces& deformed_faces, const ViewBuffer& intended,
                         const ViewBuffer& physical, const Camera& camera);

// The target point a pixel's face and barycentric coordinates name.
Eigen::Vector3d PointOnFace(const mesh::Vertices& V, const Eigen::RowVector3i& face, double u, double v);

}  // namespace anamorph::optics
