#include "cgal_mesh.h"

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/analyse_edges.h"

namespace anamorph::fab::internal {

namespace PMP = CGAL::Polygon_mesh_processing;

std::vector<Point> ToPoints(const mesh::TriMesh& mesh) {
  std::vector<Point> points;
  points.reserve(mesh.NumVertices());
  for (int v = 0; v < mesh.NumVertices(); ++v) points.emplace_back(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
  return points;
}

Soup ToSoup(const mesh::TriMesh& mesh) {
  Soup soup;
  soup.points = ToPoints(mesh);
  soup.polygons.reserve(mesh.NumFaces());
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    soup.polygons.push_back({static_cast<std::size_t>(mesh.F(f, 0)), static_cast<std::size_t>(mesh.F(f, 1)),
                             static_cast<std::size_t>(mesh.F(f, 2))});
  }
  return soup;
}

mesh::TriMesh SoupToTriMesh(const Soup& soup) {
  mesh::TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(soup.points.size()), 3);
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    out.V.row(static_cast<Eigen::Index>(i)) << soup.points[i].x(), soup.points[i].y(), soup.points[i].z();
  }
  out.F.resize(static_cast<Eigen::Index>(soup.polygons.size()), 3);
  Eigen::Index f = 0;
  for (const auto& polygon : soup.polygons) {
    if (polygon.size() != 3) continue;
    out.F.row(f++) << static_cast<int>(polygon[0]), static_cast<int>(polygon[1]), static_cast<int>(polygon[2]);
  }
  out.F.conservativeResize(f, 3);
  return out;
}

std::size_t OrientedSurfaceMesh(Soup soup, SurfaceMesh& out) {
  const std::size_t before = soup.points.size();
  PMP::orient_polygon_soup(soup.points, soup.polygons);
  out.clear();
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polygons, out);
  return soup.points.size() - before;
}

SurfaceMesh ToSurfaceMesh(const mesh::TriMesh& mesh) {
  // Checked on the indices first (linear), so the faces can be added one by
  // one; CGAL's soup conversion does the same checks far more slowly.
  const mesh::EdgeTopology topology = mesh::AnalyseEdges(mesh.F, mesh.NumVertices());
  bool repeats = false;
  for (int f = 0; f < mesh.NumFaces() && !repeats; ++f) {
    repeats = mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) || mesh.F(f, 2) == mesh.F(f, 0);
  }
  if (repeats || topology.non_manifold_edges > 0 || topology.non_manifold_vertices > 0 ||
      topology.misoriented_edges > 0) {
    throw Error("internal: mesh with " + std::to_string(mesh.NumFaces()) +
                " faces is not a combinatorial 2-manifold; repair it first (anamorph fab runs the repair)");
  }
  SurfaceMesh sm;
  sm.reserve(static_cast<SurfaceMesh::size_type>(mesh.NumVertices()),
             static_cast<SurfaceMesh::size_type>(3 * mesh.NumFaces() / 2 + topology.border_edges),
             static_cast<SurfaceMesh::size_type>(mesh.NumFaces()));
  for (int v = 0; v < mesh.NumVertices(); ++v) sm.add_vertex(Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)));
  using V = SurfaceMesh::Vertex_index;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const SurfaceMesh::Face_index added = sm.add_face(V(mesh.F(f, 0)), V(mesh.F(f, 1)), V(mesh.F(f, 2)));
    if (added == SurfaceMesh::null_face()) throw Error("internal: face " + std::to_string(f) + " could not be added");
  }
  return sm;
}

mesh::TriMesh FromSurfaceMesh(const SurfaceMesh& sm) {
  mesh::TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(sm.number_of_vertices()), 3);
  std::vector<int> index(sm.num_vertices(), -1);  // num_vertices counts removed ones too
  int next = 0;
  for (SurfaceMesh::Vertex_index v : sm.vertices()) {
    const Point& p = sm.point(v);
    out.V.row(next) << p.x(), p.y(), p.z();
    index[v.idx()] = next++;
  }
  out.F.resize(static_cast<Eigen::Index>(sm.number_of_faces()), 3);
  int f = 0;
  for (SurfaceMesh::Face_index face : sm.faces()) {
    int k = 0;
    int corner[3] = {0, 0, 0};
    for (SurfaceMesh::Vertex_index v : sm.vertices_around_face(sm.halfedge(face))) {
      if (k < 3) corner[k] = index[v.idx()];
      ++k;
    }
    if (k != 3) throw Error("internal: surface mesh face with " + std::to_string(k) + " corners; expected triangles");
    out.F.row(f++) << corner[0], corner[1], corner[2];
  }
  return out;
}

}  // namespace anamorph::fab::internal
