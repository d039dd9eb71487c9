#pragma once
// Step 4 of `anamorph fab`: scale the pattern up by the metal's shrink allowance.
#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct ShrinkOptions {
  // Allowance in percent: the pattern is scaled by 1 + percent/100 so the
  // metal, shrinking as it cools, ends at the designed size. Default +2.0 %
  // (a typical printed-pattern-to-bronze figure; enter the foundry's own).
  double percent = 2.0;
  void Check() const;
  double Factor() const { return 1.0 + percent / 100.0; }
};

// Scales about the centre of the bounding box's floor, so the part keeps
// standing where it stood. `origin` receives that point.
mesh::TriMesh ApplyShrink(const mesh::TriMesh& mesh, const ShrinkOptions& options, Eigen::Vector3d* origin = nullptr);

}  // namespace anamorph::fab
