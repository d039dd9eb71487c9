#pragma once
// Small scenes built directly in tests.
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/optical_element.h"
#include "anamorph/optics/shapes.h"

namespace anamorph::optics::testing {

inline OpticalElement ShapeElement(const std::string& name, const ShapeSpec& shape, Material material, double ior,
                                   const Eigen::Affine3d& world_from_local, bool analytic = true) {
  OpticalElement e;
  e.name = name;
  e.material = material;
  e.ior = ior;
  e.closed = shape.IsClosed();
  e.mesh = mesh::Transformed(TessellateShape(shape), world_from_local);
  if (analytic) {
    e.patches = ShapePatches(shape);
    for (auto& p : e.patches) p.world_from_local = world_from_local;
  }
  return e;
}

// An axis-aligned closed box mesh [lo, hi], outward, with flat normals per corner.
inline mesh::TriMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  mesh::TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.V.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  }
  m.F.resize(12, 3);
  m.F << 0, 2, 3, 0, 3, 1,  // z = lo
      4, 5, 7, 4, 7, 6,     // z = hi
      0, 1, 5, 0, 5, 4,     // y = lo
      2, 6, 7, 2, 7, 3,     // y = hi
      0, 4, 6, 0, 6, 2,     // x = lo
      1, 3, 7, 1, 7, 5;     // x = hi
  return m;
}

// Box as a dielectric element. Vertex normals of a box are meaningless, so
// the smoothing quadrics are the face planes: corners are split per face.
inline OpticalElement BoxElement(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                 double ior) {
  const mesh::TriMesh shared = BoxMesh(lo, hi);
  OpticalElement e;
  e.name = name;
  e.material = Material::kDielectric;
  e.ior = ior;
  e.closed = true;
  e.mesh.V.resize(36, 3);
  e.mesh.N.resize(36, 3);
  e.mesh.F.resize(12, 3);
  for (int f = 0; f < 12; ++f) {
    const Eigen::Vector3d a = shared.V.row(shared.F(f, 0)), b = shared.V.row(shared.F(f, 1)), c = shared.V.row(shared.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k) {
      e.mesh.V.row(3 * f + k) = shared.V.row(shared.F(f, k));
      e.mesh.N.row(3 * f + k) = n.transpose();
      e.mesh.F(f, k) = 3 * f + k;
    }
  }
  return e;
}

}  // namespace anamorph::optics::testing
