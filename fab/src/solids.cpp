#include "anamorph/fab/solids.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "anamorph/mesh/error.h"

namespace anamorph::fab {

mesh::TriMesh MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments) {
  const Eigen::Vector3d axis = b - a;
  if (!(axis.norm() > 0.0) || !(radius > 0.0) || segments < 3) {
    throw Error("cylinder: needs distinct end points, radius > 0 and at least 3 segments");
  }
  const Eigen::Vector3d w = axis.normalized();
  const Eigen::Vector3d u = w.unitOrthogonal(), v = w.cross(u);
  mesh::TriMesh out;
  out.V.resize(2 * segments + 2, 3);
  for (int i = 0; i < segments; ++i) {
    const double t = 2.0 * std::numbers::pi * i / segments;
    const Eigen::Vector3d r = radius * (std::cos(t) * u + std::sin(t) * v);
    out.V.row(i) = (a + r).transpose();
    out.V.row(segments + i) = (b + r).transpose();
  }
  const int ca = 2 * segments, cb = 2 * segments + 1;
  out.V.row(ca) = a.transpose();
  out.V.row(cb) = b.transpose();
  out.F.resize(4 * segments, 3);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    // (u, v, w) is right-handed, so i -> j runs counter-clockwise seen from b.
    out.F.row(4 * i + 0) << i, j, segments + j;
    out.F.row(4 * i + 1) << i, segments + j, segments + i;
    out.F.row(4 * i + 2) << ca, j, i;
    out.F.row(4 * i + 3) << cb, segments + i, segments + j;
  }
  return out;
}

}  // namespace anamorph::fab
