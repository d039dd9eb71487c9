#pragma once
// Test sculptures for the fab tests and benchmarks: a smoothly deformed torus
// knot (the shape `anamorph sculpt` produces), optionally damaged the way a
// deformation or an exporter damages meshes.
#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab::testing {

struct SculptureOptions {
  double size_mm = 90.0;  // about the largest extent
  int segments = 300;     // along the knot
  int sides = 24;         // around the tube
  bool fold = false;      // pleat a band of the tube over itself (self-intersections)
  bool hole = false;      // delete a few faces (an open border)
};

inline mesh::TriMesh MakeSculpture(const SculptureOptions& o) {
  mesh::TorusKnotOptions knot;
  knot.segments = o.segments;
  knot.sides = o.sides;
  knot.tube_radius = 0.3;
  mesh::TriMesh m = mesh::MakeTorusKnot(knot);
  const mesh::Vertices original = m.V;
  if (o.fold) {
    // Rows i0..i0+W are re-sampled at a non-monotone parameter, so the band
    // folds back over itself, with a small normal offset so the layers cross.
    const int i0 = o.segments / 4, w = std::max(8, o.segments / 25);
    for (int i = 0; i <= w; ++i) {
      const double u = static_cast<double>(i) / w;
      const double folded = i0 + w * (u + 0.3 * std::sin(2.0 * std::numbers::pi * u));
      const int r0 = static_cast<int>(std::floor(folded));
      const double t = folded - r0;
      for (int j = 0; j < o.sides; ++j) {
        const int a = ((r0 % o.segments) * o.sides) + j, b = (((r0 + 1) % o.segments) * o.sides) + j;
        const Eigen::RowVector3d p = (1.0 - t) * original.row(a) + t * original.row(b);
        m.V.row((i0 + i) * o.sides + j) = p + m.N.row((i0 + i) * o.sides + j) * 0.002 * std::sin(2.0 * std::numbers::pi * u);
      }
    }
  }
  if (o.hole) {
    // Two rows by three sides of quads removed: 12 triangles.
    const int i0 = 3 * o.segments / 4;
    mesh::Faces kept(m.NumFaces(), 3);
    int n = 0;
    for (int f = 0; f < m.NumFaces(); ++f) {
      const int i = f / (2 * o.sides), j = (f / 2) % o.sides;
      if (i >= i0 && i < i0 + 2 && j < 3) continue;
      kept.row(n++) = m.F.row(f);
    }
    kept.conservativeResize(n, 3);
    m.F = kept;
  }
  m.N.resize(0, 3);
  // Scale (the knot spans about 3.6 units) and deform smoothly: a stretch that
  // grows with height and a gentle bend, like an anamorphic sculpture.
  const double s = o.size_mm / 3.6;
  for (int v = 0; v < m.NumVertices(); ++v) {
    const double x = m.V(v, 0) * s, y = m.V(v, 1) * s, z = m.V(v, 2) * s;
    const double h = z / o.size_mm;
    m.V.row(v) << x * (1.0 + 0.3 * h), y * (1.0 - 0.15 * h) + 0.1 * x * x / o.size_mm, 1.4 * z;
  }
  return m;
}

}  // namespace anamorph::fab::testing
