#include "anamorph/mesh/vertex_normals.h"

namespace anamorph::mesh {

Vertices VertexNormals(const Vertices& V, const Faces& F) {
  Vertices N = Vertices::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a).transpose();  // |.| = 2 * area
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += area_normal;
  }
  for (int v = 0; v < N.rows(); ++v) {
    const double length = N.row(v).norm();
    if (length > 0) N.row(v) /= length;
  }
  return N;
}

}  // namespace anamorph::mesh
