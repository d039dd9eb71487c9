#include "anamorph/optics/cap_torn_borders.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <deque>
#include <map>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "anamorph/optics/deform.h"

namespace anamorph::optics {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;  // mesh vertex index
using FaceInfo = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;      // nesting level
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceInfo>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// Borders that cross as seen from the eye are refused, not cut: a cap
// corner must be a vertex the surface already has.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

std::uint64_t EdgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

struct Borders {
  std::unordered_map<std::uint64_t, int> edge_faces;  // undirected edge -> faces using it
  std::vector<std::pair<int, int>> halfedges;           // a -> b as a face of the surface runs it, used once
};

Borders FindBorders(const mesh::Faces& F) {
  Borders b;
  b.edge_faces.reserve(static_cast<size_t>(F.rows()) * 3 / 2 + 1);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++b.edge_faces[EdgeKey(F(f, k), F(f, (k + 1) % 3))];
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), c = F(f, (k + 1) % 3);
      if (b.edge_faces[EdgeKey(a, c)] == 1) b.halfedges.emplace_back(a, c);
    }
  }
  return b;
}

// Removes, until none is left, the faces with two or three edges on the
// border: spikes of the tear, whose cap would be the face itself again.
int TrimSpikes(mesh::Faces& F) {
  int removed = 0;
  for (;;) {
    std::unordered_map<std::uint64_t, int> edge_faces;
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++edge_faces[EdgeKey(F(f, k), F(f, (k + 1) % 3))];
    int kept = 0;
    for (int f = 0; f < F.rows(); ++f) {
      int on_border = 0;
      for (int k = 0; k < 3; ++k) on_border += edge_faces[EdgeKey(F(f, k), F(f, (k + 1) % 3))] == 1;
      if (on_border < 2) F.row(kept++) = F.row(f);
    }
    if (kept == F.rows()) return removed;
    removed += static_cast<int>(F.rows()) - kept;
    F.conservativeResize(kept, 3);
  }
}

int FindRoot(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// One group of loops capped together: they took one path and border one optic.
struct Group {
  std::vector<int> vertices;
  std::vector<std::pair<int, int>> halfedges;
  int element = -1;
};

// The optic each loop borders: its own entry element when seen through the
// optics, else the one its torn-off neighbours entered (most votes).
std::vector<int> LoopElements(const mesh::TriMesh& target, const VertexPaths& paths, const std::vector<int>& loop_of,
                              int loops) {
  std::vector<std::map<int, int>> votes(loops);
  for (int f = 0; f < target.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = target.F(f, k);
      if (loop_of[v] < 0) continue;
      if (paths.entry[v] >= 0) {
        ++votes[loop_of[v]][paths.entry[v]];
        continue;
      }
      for (int j = 1; j < 3; ++j) {
        const int w = target.F(f, (k + j) % 3);
        if (paths.entry[w] >= 0) ++votes[loop_of[v]][paths.entry[w]];
      }
    }
  }
  std::vector<int> element(loops, -1);
  for (int l = 0; l < loops; ++l) {
    int best = 0;
    for (const auto& [e, n] : votes[l])
      if (n > best) best = n, element[l] = e;
  }
  return element;
}

// Floods nesting levels from the outside: crossing a border adds one, so the
// inside of the capped region has odd levels.
void MarkNesting(Cdt& cdt) {
  for (Cdt::Face_handle f : cdt.all_face_handles()) f->info() = -1;
  std::deque<std::pair<Cdt::Face_handle, int>> seeds{{cdt.infinite_face(), 0}};
  while (!seeds.empty()) {
    auto [seed, level] = seeds.front();
    seeds.pop_front();
    if (seed->info() != -1) continue;
    std::deque<Cdt::Face_handle> queue{seed};
    seed->info() = level;
    while (!queue.empty()) {
      Cdt::Face_handle f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        Cdt::Face_handle n = f->neighbor(i);
        if (n->info() != -1) continue;
        if (cdt.is_constrained({f, i})) {
          seeds.emplace_back(n, level + 1);
        } else {
          n->info() = level;
          queue.push_back(n);
        }
      }
    }
  }
}

int SurfaceFaces(const Borders& borders, std::uint64_t key) {
  const auto it = borders.edge_faces.find(key);
  return it == borders.edge_faces.end() ? 0 : it->second;
}

// The cap of one group, or nothing when it would not close the group's
// loops into a 2-manifold.
std::vector<Eigen::Vector3i> CapGroup(const mesh::TriMesh& target, const Eigen::Vector3d& eye, const Eigen::Vector3d& axis,
                                      const Group& group, const Borders& borders) {
  // Polar coordinates on the cone of eye rays: the direction around the axis,
  // at a radius equal to the distance from the eye (injective off the axis).
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  Cdt cdt;
  std::unordered_map<int, Cdt::Vertex_handle> handle;
  for (int v : group.vertices) {
    const Eigen::Vector3d to = target.V.row(v).transpose() - eye;
    const Eigen::Vector2d around(to.dot(e1), to.dot(e2));
    if (!(around.norm() > 0)) return {};  // on the axis: no direction around it
    const Eigen::Vector2d polar = to.norm() * around.normalized();
    const std::size_t before = cdt.number_of_vertices();
    Cdt::Vertex_handle h = cdt.insert(Kernel::Point_2(polar.x(), polar.y()));
    if (cdt.number_of_vertices() == before) return {};  // two corners on one ray at one distance
    h->info() = v;
    handle[v] = h;
  }
  try {
    for (const auto& [a, b] : group.halfedges) cdt.insert_constraint(handle[a], handle[b]);
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    return {};
  }
  for (const auto& [a, b] : group.halfedges) {
    Cdt::Face_handle f;
    int i = 0;
    if (!cdt.is_edge(handle[a], handle[b], f, i)) return {};  // a border passes through another corner
  }
  MarkNesting(cdt);
  // The surface runs each border edge one way; its cap must run it the other.
  auto directed = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
  std::unordered_set<std::uint64_t> runs;  // the border edges as the surface runs them
  for (const auto& [a, b] : group.halfedges) runs.insert(directed(a, b));
  std::vector<Eigen::Vector3i> cap;
  std::unordered_map<std::uint64_t, int> cap_edges;
  // Regions of the inside connected across unconstrained edges turn one way each.
  std::map<Cdt::Face_handle, int> region;
  std::vector<int> flip_votes, keep_votes;
  for (Cdt::Face_handle f : cdt.finite_face_handles()) {
    if (f->info() % 2 == 0 || region.count(f)) continue;
    const int id = static_cast<int>(flip_votes.size());
    flip_votes.push_back(0);
    keep_votes.push_back(0);
    std::deque<Cdt::Face_handle> queue{f};
    region[f] = id;
    while (!queue.empty()) {
      Cdt::Face_handle g = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        const int from = g->vertex(Cdt::ccw(i))->info(), to = g->vertex(Cdt::cw(i))->info();
        if (cdt.is_constrained({g, i})) {
          (runs.count(directed(from, to)) ? flip_votes : keep_votes)[id]++;
          continue;
        }
        Cdt::Face_handle n = g->neighbor(i);
        if (cdt.is_infinite(n) || region.count(n)) continue;
        region[n] = id;
        queue.push_back(n);
      }
    }
  }
  for (int id = 0; id < static_cast<int>(flip_votes.size()); ++id)
    if (flip_votes[id] > 0 && keep_votes[id] > 0) return {};  // a region that would turn both ways
  for (const auto& [f, id] : region) {
    Eigen::Vector3i face(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info());
    if (flip_votes[id] > 0) std::swap(face[1], face[2]);
    cap.push_back(face);
    for (int k = 0; k < 3; ++k) ++cap_edges[EdgeKey(face[k], face[(k + 1) % 3])];
  }
  // The regions were visited by address: sorted, the cap is the same on every run.
  std::sort(cap.begin(), cap.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  // Closed afterwards: each border edge gets one cap face, each new edge two,
  // and no cap edge doubles an edge inside the surface.
  for (const auto& [key, n] : cap_edges)
    if (SurfaceFaces(borders, key) + n != 2) return {};
  for (const auto& [a, b] : group.halfedges)
    if (!cap_edges.count(EdgeKey(a, b))) return {};
  return cap;
}

}  // namespace

CapSummary CapTornBorders(const mesh::TriMesh& target, const VertexPaths& paths, const Eigen::Vector3d& eye,
                          const std::vector<Eigen::Vector3d>& optic_centres, mesh::TriMesh& deformed) {
  CapSummary summary;
  summary.spikes_removed = TrimSpikes(deformed.F);
  summary.first_cap_face = deformed.NumFaces();
  const Borders borders = FindBorders(deformed.F);
  if (borders.halfedges.empty()) return summary;

  // Loops: border vertices joined by border edges.
  const int n = target.NumVertices();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> on_border(n, 0);
  for (const auto& [a, b] : borders.halfedges) {
    on_border[a] = on_border[b] = 1;
    parent[FindRoot(parent, a)] = FindRoot(parent, b);
  }
  std::vector<int> loop_of(n, -1), loop_index(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!on_border[v]) continue;
    const int root = FindRoot(parent, v);
    if (loop_index[root] < 0) loop_index[root] = summary.loops++;
    loop_of[v] = loop_index[root];
  }
  const std::vector<int> element = LoopElements(target, paths, loop_of, summary.loops);

  // Groups: one path, one optic.
  std::map<std::pair<std::uint64_t, int>, Group> groups;
  std::vector<Group*> group_of_loop(summary.loops, nullptr);
  for (int v = 0; v < n; ++v) {
    if (loop_of[v] < 0) continue;
    Group*& g = group_of_loop[loop_of[v]];
    if (g == nullptr) {
      g = &groups[{paths.signature[v], element[loop_of[v]]}];
      g->element = element[loop_of[v]];
    }
    g->vertices.push_back(v);
  }
  for (const auto& [a, b] : borders.halfedges) group_of_loop[loop_of[a]]->halfedges.emplace_back(a, b);
  auto cap_group = [&](const Group& group) {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    if (group.element >= 0 && group.element < static_cast<int>(optic_centres.size())) {
      axis = optic_centres[group.element] - eye;
    } else {
      for (int v : group.vertices) axis += (target.V.row(v).transpose() - eye).normalized();
    }
    if (!(axis.norm() > 0)) return false;
    const std::vector<Eigen::Vector3i> cap = CapGroup(target, eye, axis.normalized(), group, borders);
    if (cap.empty()) return false;
    const int start = deformed.NumFaces();
    deformed.F.conservativeResize(start + static_cast<int>(cap.size()), 3);
    for (size_t k = 0; k < cap.size(); ++k) deformed.F.row(start + static_cast<int>(k)) = cap[k].transpose();
    summary.cap_faces += static_cast<int>(cap.size());
    return true;
  };
  for (const auto& [key, group] : groups) {
    std::map<int, Group> by_loop;  // the group's loops one by one, when together they cross as seen from the eye
    for (int v : group.vertices) by_loop[loop_of[v]].vertices.push_back(v);
    if (cap_group(group)) {
      summary.capped_loops += static_cast<int>(by_loop.size());
      continue;
    }
    if (by_loop.size() == 1) {
      ++summary.uncapped_loops;
      continue;
    }
    for (const auto& [a, b] : group.halfedges) by_loop[loop_of[a]].halfedges.emplace_back(a, b);
    for (auto& [loop, single] : by_loop) {
      single.element = group.element;
      ++(cap_group(single) ? summary.capped_loops : summary.uncapped_loops);
    }
  }
  return summary;
}

}  // namespace anamorph::optics
