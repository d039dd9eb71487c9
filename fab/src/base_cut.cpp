#include "anamorph/fab/base_cut.h"

#include "anamorph/fab/boolean.h"
#include "anamorph/fab/solids.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"

namespace anamorph::fab {

void BaseCutOptions::Check() const {
  if (!(height_mm >= 0.0)) throw Error("base.height_mm = " + Str(height_mm) + ": must be >= 0");
}

mesh::TriMesh CutBase(const mesh::TriMesh& solid, const BaseCutOptions& options, double* plane_z) {
  options.Check();
  const Eigen::AlignedBox3d box = mesh::BoundingBox(solid.V);
  const double z = box.min().z() + options.height_mm;
  if (plane_z) *plane_z = z;
  if (options.height_mm == 0.0) return solid;
  if (z >= box.max().z()) {
    throw Error("base.height_mm = " + Str(options.height_mm) + ": must be below the part's height " +
                Str(box.sizes().z()) + " mm");
  }
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(1.0 + 0.1 * box.sizes().maxCoeff());
  Eigen::Vector3d lo = box.min() - margin, hi = box.max() + margin;
  hi.z() = z;
  return Difference(solid, mesh::MakeBox(lo, hi), "base cut");
}

}  // namespace anamorph::fab
