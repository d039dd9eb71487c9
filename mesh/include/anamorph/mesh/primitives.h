#pragma once
// Procedural meshes: test shapes and the bundled example sculpture.
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Unit-radius icosphere, `subdivisions` times split (20 * 4^s faces), centred
// at the origin, with exact unit normals.
TriMesh MakeIcosphere(int subdivisions, double radius = 1.0);

// Latitude/longitude sphere: a different triangulation of the same surface.
TriMesh MakeUvSphere(int rings, int segments, double radius = 1.0);

// Axis-aligned closed box from `lo` to `hi`, 8 vertices and 12 outward triangles.
TriMesh MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

struct TorusKnotOptions {
  int p = 2;                  // turns around the torus axis
  int q = 3;                  // turns through the hole
  double radius = 1.0;        // torus radius of the centre line
  double tube_radius = 0.25;  // radius of the tube around the centre line
  int segments = 600;         // along the knot
  int sides = 40;             // around the tube
  void Check() const;
};

// A closed, outward-oriented (p, q) torus knot tube: segments * sides vertices.
TriMesh MakeTorusKnot(const TorusKnotOptions& options);

}  // namespace anamorph::mesh
