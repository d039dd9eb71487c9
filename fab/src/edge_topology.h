#pragma once
// Internal: combinatorial checks of an indexed triangle soup (no geometry).
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab::internal {

struct EdgeTopology {
  int border_edges = 0;           // undirected edges used by one face
  int non_manifold_edges = 0;     // used by three or more faces
  int misoriented_edges = 0;      // two faces traverse the edge in the same direction
  int non_manifold_vertices = 0;  // incident faces form more than one fan
  int components = 0;             // connected through shared edges
  std::vector<int> face_component;  // component index of each face
};

EdgeTopology AnalyseEdges(const mesh::Faces& F, int vertex_count);

}  // namespace anamorph::fab::internal
