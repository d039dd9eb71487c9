#include "edge_topology.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace anamorph::fab::internal {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(int a, int b) { parent[Find(a)] = Find(b); }
};

struct HalfEdge {
  int lo, hi;    // sorted vertex pair
  int face, k;   // face and its corner at which the edge starts
  bool forward;  // true when the face runs lo -> hi
};

}  // namespace

EdgeTopology AnalyseEdges(const mesh::Faces& F, int vertex_count) {
  const int nf = static_cast<int>(F.rows());
  std::vector<HalfEdge> edges;
  edges.reserve(3 * static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.push_back({std::min(a, b), std::max(a, b), f, k, a < b});
    }
  }
  tbb::parallel_sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.face < y.face;
  });
  EdgeTopology out;
  UnionFind faces(nf);
  UnionFind corners(3 * nf);  // corner (f, k) = 3f + k; joined across manifold edges
  auto corner_of = [&](int f, int v) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) == v) return 3 * f + k;
    return 3 * f;
  };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t n = j - i;
    if (n == 1) ++out.border_edges;
    if (n > 2) ++out.non_manifold_edges;
    for (std::size_t e = i + 1; e < j; ++e) faces.Join(edges[i].face, edges[e].face);
    if (n == 2) {
      if (edges[i].forward == edges[i + 1].forward) ++out.misoriented_edges;
      const int f = edges[i].face, g = edges[i + 1].face;
      corners.Join(corner_of(f, edges[i].lo), corner_of(g, edges[i].lo));
      corners.Join(corner_of(f, edges[i].hi), corner_of(g, edges[i].hi));
    }
    i = j;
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
  out.face_component.assign(nf, -1);
  std::vector<int> label(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int root = faces.Find(f);
    if (label[root] < 0) label[root] = out.components++;
    out.face_component[f] = label[root];
  }
  return out;
}

}  // namespace anamorph::fab::internal
