#include "anamorph/mesh/analyse_edges.h"

#include <algorithm>
#include <numeric>
#include <vector>

namespace anamorph::mesh {
namespace {

struct EdgeUnionFind {
  std::vector<int> parent;
  explicit EdgeUnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(int a, int b) { parent[Find(a)] = Find(b); }
};

struct HalfEdge {
  int hi;      // larger vertex of the edge (the smaller one is the bucket)
  int corner;  // 3 * face + k: the edge runs from corner k to corner k + 1
};

}  // namespace

EdgeTopology AnalyseEdges(const Faces& F, int vertex_count) {
  const int nf = static_cast<int>(F.rows());
  // Half-edges bucketed by their smaller vertex (a counting sort: linear, and
  // it keeps the mesh's locality), then ordered by the larger one inside each
  // small bucket, so the faces of one undirected edge are adjacent.
  std::vector<int> start(static_cast<std::size_t>(vertex_count) + 2, 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++start[std::min(F(f, k), F(f, (k + 1) % 3)) + 2];
  for (int v = 0; v < vertex_count; ++v) start[v + 2] += start[v + 1];
  std::vector<HalfEdge> edges(3 * static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges[start[std::min(a, b) + 1]++] = {std::max(a, b), 3 * f + k};
    }
  }
  // Now bucket v is edges[start[v], start[v + 1]).
  for (int v = 0; v < vertex_count; ++v) {
    std::sort(edges.begin() + start[v], edges.begin() + start[v + 1], [](const HalfEdge& x, const HalfEdge& y) {
      return x.hi != y.hi ? x.hi < y.hi : x.corner < y.corner;
    });
  }
  auto forward = [&](const HalfEdge& e) {  // the face runs from the smaller vertex to the larger
    return F(e.corner / 3, e.corner % 3) < e.hi;
  };

  EdgeTopology out;
  EdgeUnionFind faces(nf);
  EdgeUnionFind corners(3 * nf);  // corner (f, k) = 3f + k; joined across manifold edges
  EdgeUnionFind border(vertex_count);  // vertices joined along border edges: one set per loop
  std::vector<char> on_border(vertex_count, 0);
  auto corner_of = [&](int f, int v) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) == v) return 3 * f + k;
    return 3 * f;
  };
  for (int v = 0; v < vertex_count; ++v) {
    for (int i = start[v]; i < start[v + 1];) {
      int j = i;
      while (j < start[v + 1] && edges[j].hi == edges[i].hi) ++j;
      const int n = j - i;
      if (n == 1) {
        ++out.border_edges;
        border.Join(v, edges[i].hi);
        on_border[v] = on_border[edges[i].hi] = 1;
      }
      if (n > 2) ++out.non_manifold_edges;
      for (int e = i + 1; e < j; ++e) faces.Join(edges[i].corner / 3, edges[e].corner / 3);
      if (n == 2) {
        if (forward(edges[i]) == forward(edges[i + 1])) ++out.misoriented_edges;
        const int f = edges[i].corner / 3, g = edges[i + 1].corner / 3, hi = edges[i].hi;
        corners.Join(corner_of(f, v), corner_of(g, v));
        corners.Join(corner_of(f, hi), corner_of(g, hi));
      }
      i = j;
    }
  }
  // A vertex is manifold when all its corners fall in one fan.
  std::vector<int> fan(vertex_count, -1);
  std::vector<char> counted(vertex_count, 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k), root = corners.Find(3 * f + k);
      if (fan[v] < 0) {
        fan[v] = root;
      } else if (fan[v] != root && !counted[v]) {
        counted[v] = 1;
        ++out.non_manifold_vertices;
      }
    }
  }
  for (int v = 0; v < vertex_count; ++v) {
    if (on_border[v] && border.Find(v) == v) ++out.border_loops;
  }
  out.face_component.assign(nf, -1);
  std::vector<int> label(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int root = faces.Find(f);
    if (label[root] < 0) label[root] = out.components++;
    out.face_component[f] = label[root];
  }
  return out;
}

}  // namespace anamorph::mesh
