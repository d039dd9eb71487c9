#include "anamorph/fab/boolean.h"

#include <CGAL/Polygon_mesh_processing/corefinement.h>

#include <string>

#include "anamorph/mesh/error.h"
#include "cgal_mesh.h"

namespace anamorph::fab {

namespace PMP = CGAL::Polygon_mesh_processing;

mesh::TriMesh Difference(const mesh::TriMesh& a, const mesh::TriMesh& b, const char* what) {
  internal::SurfaceMesh sa = internal::ToSurfaceMesh(a), sb = internal::ToSurfaceMesh(b), result;
  if (!PMP::corefine_and_compute_difference(sa, sb, result)) {
    throw Error(std::string(what) + ": CGAL corefinement could not form a manifold result (the cut touches the "
                "mesh along an edge or vertex); move or resize the cutter slightly");
  }
  internal::RemoveDegenerateFaces(result);
  return internal::FromSurfaceMesh(result);
}

}  // namespace anamorph::fab
