#pragma once
// Combinatorial checks of an indexed triangle soup (no geometry): is it
// closed, 2-manifold, consistently wound, and in how many pieces.
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

struct EdgeTopology {
  int border_edges = 0;           // undirected edges used by one face
  int border_loops = 0;           // connected chains of border edges (two holes sharing a corner count once)
  int non_manifold_edges = 0;     // used by three or more faces
  int misoriented_edges = 0;      // two faces traverse the edge in the same direction
  int non_manifold_vertices = 0;  // incident faces form more than one fan
  int components = 0;             // connected through shared edges
  std::vector<int> face_component;  // #F: component index of each face

  // A closed 2-manifold surface as far as its edges tell: no holes, no edge
  // shared by more than two faces.
  bool Closed() const { return border_edges == 0 && non_manifold_edges == 0; }
};

// F: #F x 3 vertex indices, each in 0..vertex_count-1. Linear in #F (a
// counting sort of the half-edges by their smaller vertex).
EdgeTopology AnalyseEdges(const Faces& F, int vertex_count);

}  // namespace anamorph::mesh
