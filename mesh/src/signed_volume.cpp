#include "anamorph/mesh/signed_volume.h"

namespace anamorph::mesh {

double SignedVolume(const Vertices& V, const Faces& F) {
  double six_volume = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

}  // namespace anamorph::mesh
