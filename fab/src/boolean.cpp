#include "anamorph/fab/boolean.h"

#include <CGAL/Polygon_mesh_processing/corefinement.h>

#include <string>

#include "anamorph/mesh/error.h"
#include "cgal_mesh.h"

namespace anamorph::fab {

namespace PMP = CGAL::Polygon_mesh_processing;

mesh::TriMesh Difference(const mesh::TriMesh& a, const mesh::TriMesh& b, const char* what) {
  internal::SurfaceMesh sa = internal::ToSurfaceMesh(a), sb = internal::ToSurfaceMesh(b);
  // In place: the result replaces `sa`, so the faces away from the cut are
  // not copied into a new mesh (half the time for a small cutter in a large
  // shell).
  if (!PMP::corefine_and_compute_difference(sa, sb, sa)) {
    throw Error(std::string(what) + ": CGAL corefinement could not form a manifold result (the cut touches the "
                "mesh along an edge or vertex); move or resize the cutter slightly");
  }
  internal::RemoveDegenerateFaces(sa);  // also drops the removed elements
  return internal::FromSurfaceMesh(sa);
}

}  // namespace anamorph::fab
