#pragma once
// Last-resort repair: CGAL 3D alpha wrapping of a triangle soup. The result is
// always closed, 2-manifold, free of self-intersections and strictly encloses
// the input, at the cost of detail finer than alpha.
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct AlphaWrapOptions {
  double alpha_mm = 1.2;   // largest gap the wrap does not enter; cost grows as 1/alpha^2
  double offset_mm = 0.1;  // distance of the wrap outside the input
  void Check() const;
};

// Any triangle soup (open, non-manifold, self-intersecting) in; solid out.
mesh::TriMesh AlphaWrap(const mesh::TriMesh& soup, const AlphaWrapOptions& options);

}  // namespace anamorph::fab
