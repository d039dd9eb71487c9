#pragma once
// Step 1 of `anamorph fab`: is a triangle mesh a solid a foundry or printer accepts?
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct ValidateSolidOptions {
  // Look for pairs of intersecting faces (CGAL box intersection, the costly
  // part of validation). Default true.
  bool self_intersections = true;
  void Check() const {}
};

struct SolidCheck {
  int vertices = 0;
  int triangles = 0;
  int border_edges = 0;           // edges with one face: the mesh has holes
  int non_manifold_edges = 0;     // edges with three or more faces
  int non_manifold_vertices = 0;  // vertices whose faces form several fans
  int misoriented_edges = 0;      // neighbours wound in opposite senses
  int degenerate_faces = 0;       // collinear corners (exact predicate)
  int self_intersections = 0;     // pairs of faces that intersect away from shared corners
  int components = 0;             // connected through shared edges
  bool closed = false;            // no border edges
  bool manifold = false;          // no non-manifold edges or vertices
  bool oriented = false;          // consistently wound
  bool self_intersecting = false;
  bool bounds_volume = false;     // CGAL does_bound_a_volume: closed, outward, nested shells alternate
  double volume_mm3 = 0.0;        // signed, divergence theorem
  double area_mm2 = 0.0;

  bool IsSolid() const {
    return closed && manifold && oriented && !self_intersecting && bounds_volume && degenerate_faces == 0;
  }
  // One readable line per problem found (empty for a valid solid).
  std::vector<std::string> Problems() const;
};

// Throws anamorph::Error (naming `what`) for an empty mesh, NaN/Inf
// coordinates or out-of-range indices; reports everything else.
SolidCheck ValidateSolid(const mesh::TriMesh& mesh, const ValidateSolidOptions& options = {},
                         const std::string& what = "mesh");

}  // namespace anamorph::fab
