#include "anamorph/mesh/bounding_box.h"

namespace anamorph::mesh {

Eigen::AlignedBox3d BoundingBox(const Vertices& V) {
  Eigen::AlignedBox3d box;
  if (V.rows() == 0) return box;
  box.min() = V.colwise().minCoeff().transpose();
  box.max() = V.colwise().maxCoeff().transpose();
  return box;
}

}  // namespace anamorph::mesh
