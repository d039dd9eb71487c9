#pragma once
// Small scenes built directly in tests.
#include "anamorph/mesh/primitives.h"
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
    for (auto& p : e.patches) p.SetWorldFromLocal(world_from_local);
  }
  return e;
}

// Box as a dielectric element. Vertex normals of a box are meaningless, so
// the smoothing quadrics are the face planes: corners are split per face.
inline OpticalElement BoxElement(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                 double ior) {
  const mesh::TriMesh shared = mesh::MakeBox(lo, hi);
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

// A 1 m square mirror in the plane y = 0, facing the viewer at -y.
inline OpticalElement PlaneMirror(bool analytic) {
  ShapeSpec plane;
  plane.type = ShapeType::kPlane;
  plane.width = 1000;
  plane.length = 1000;
  plane.resolution = 64;
  return ShapeElement("wall", plane, Material::kMirror, 1, Eigen::Affine3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())),
                      analytic);
}

// A torus knot (radius 60) behind the plane mirror, y 190..310.
inline mesh::TriMesh Knot() {
  mesh::TorusKnotOptions k;
  k.radius = 60;
  k.tube_radius = 18;
  k.segments = 300;
  k.sides = 24;
  return mesh::Transformed(mesh::MakeTorusKnot(k), mesh::MakeSimilarity({40, 250, 30}, {0.3, 0.2, 0.1}));
}

}  // namespace anamorph::optics::testing
