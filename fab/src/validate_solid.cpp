#include "anamorph/fab/validate_solid.h"

#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <tbb/parallel_invoke.h>

#include <iterator>

#include "anamorph/fab/measure.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/validate.h"
#include "bounds_volume.h"
#include "cgal_mesh.h"
#include "anamorph/mesh/analyse_edges.h"
#include "self_intersections.h"

namespace anamorph::fab {

namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

// Counts without storing the pairs.
struct CountingIterator {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  std::size_t* count;
  CountingIterator& operator*() { return *this; }
  CountingIterator& operator++() { return *this; }
  CountingIterator operator++(int) { return *this; }
  template <class T>
  CountingIterator& operator=(const T&) {
    ++*count;
    return *this;
  }
};

}  // namespace

std::vector<std::string> SolidCheck::Problems() const {
  std::vector<std::string> out;
  if (border_edges > 0) out.push_back("not closed: " + std::to_string(border_edges) + " border edges (holes)");
  if (non_manifold_edges > 0) out.push_back(std::to_string(non_manifold_edges) + " non-manifold edges (3+ faces)");
  if (non_manifold_vertices > 0) out.push_back(std::to_string(non_manifold_vertices) + " non-manifold vertices");
  if (misoriented_edges > 0) out.push_back(std::to_string(misoriented_edges) + " edges between faces of opposite winding");
  if (degenerate_faces > 0) out.push_back(std::to_string(degenerate_faces) + " degenerate (zero-area) faces");
  if (self_intersecting) out.push_back(std::to_string(self_intersections) + " pairs of self-intersecting faces");
  if (!bounds_volume) out.push_back("does not bound a volume");
  return out;
}

SolidCheck ValidateSolid(const mesh::TriMesh& mesh, const ValidateSolidOptions& options, const std::string& what) {
  options.Check();
  mesh::ValidateMesh(mesh, what, {.allow_degenerate_faces = true});
  SolidCheck check;
  check.vertices = mesh.NumVertices();
  check.triangles = mesh.NumFaces();
  // The edge analysis (sequential) runs beside the self-intersection test
  // (parallel), which assumes what the analysis then confirms for a
  // manifold, consistently wound mesh; otherwise its pairs are not used.
  // One copy of the points in CGAL's kernel serves all the exact checks.
  mesh::EdgeTopology topology;
  std::vector<internal::Point> points;
  internal::SelfIntersections found;
  tbb::parallel_invoke([&] { topology = mesh::AnalyseEdges(mesh.F, mesh.NumVertices()); },
                       [&] {
                         points = internal::ToPoints(mesh);
                         found = internal::FindSelfIntersections(points, mesh.F, options.self_intersections);
                       });
  check.border_edges = topology.border_edges;
  check.non_manifold_edges = topology.non_manifold_edges;
  check.non_manifold_vertices = topology.non_manifold_vertices;
  check.misoriented_edges = topology.misoriented_edges;
  check.components = topology.components;
  check.closed = topology.border_edges == 0;
  check.manifold = topology.non_manifold_edges == 0 && topology.non_manifold_vertices == 0;
  check.oriented = topology.misoriented_edges == 0;
  check.volume_mm3 = mesh::SignedVolume(mesh.V, mesh.F);
  check.area_mm2 = SurfaceArea(mesh);

  check.degenerate_faces = found.degenerate_faces;
  if (options.self_intersections && check.manifold && check.oriented) {
    // Counted as CGAL counts them: a degenerate face is one "pair".
    check.self_intersections = static_cast<int>(found.pairs) + found.degenerate_faces;
  } else if (options.self_intersections) {
    // CGAL orients the soup first (splitting non-manifold vertices and
    // edges), so that faces sharing two vertices share an edge.
    internal::SurfaceMesh sm;
    internal::OrientedSurfaceMesh(internal::ToSoup(mesh), sm);
    std::size_t pairs = 0;
    PMP::self_intersections<CGAL::Parallel_if_available_tag>(faces(sm), sm, CountingIterator{&pairs});
    check.self_intersections = static_cast<int>(pairs);
  }
  check.self_intersecting = check.self_intersections > 0;
  if (check.closed && check.manifold && check.oriented && !check.self_intersecting && check.degenerate_faces == 0) {
    // Like CGAL, BoundsVolume also accepts an inside-out shell (bounding the
    // complement); a casting needs the outward one.
    check.bounds_volume = check.volume_mm3 > 0.0 && internal::BoundsVolume(points, mesh.F, topology);
  }
  return check;
}

}  // namespace anamorph::fab
