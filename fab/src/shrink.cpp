#include "anamorph/fab/shrink.h"

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"

namespace anamorph::fab {

void ShrinkOptions::Check() const {
  if (!(percent > -50.0 && percent < 50.0)) {
    throw Error("shrink.percent = " + Str(percent) + ": must be in (-50, 50); bronze is about 1.5 to 2.5");
  }
}

mesh::TriMesh ApplyShrink(const mesh::TriMesh& mesh, const ShrinkOptions& options, Eigen::Vector3d* origin) {
  options.Check();
  const Eigen::AlignedBox3d box = mesh::BoundingBox(mesh.V);
  Eigen::Vector3d o = box.center();
  o.z() = box.min().z();
  if (origin) *origin = o;
  mesh::TriMesh out = mesh;
  const double s = options.Factor();
  out.V = ((mesh.V.rowwise() - o.transpose()) * s).rowwise() + o.transpose();
  return out;
}

}  // namespace anamorph::fab
