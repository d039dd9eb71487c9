#pragma once
// Test mirrors for deflectometry: a concave spherical dome (the pressed
// 1000 mm dome of the paper's Fig. 17) with an optional polishing ripple and a
// local dent, meshed on a regular xy grid with exact analytic normals.
//   z(x, y) = R - sqrt(R^2 - r^2)                       (vertex at the origin, concave up)
//           + ripple_amplitude sin(2 pi u / ripple_wavelength),  u = x cos a + y sin a
//           - dent_depth exp(-|p - dent_center|^2 / (2 dent_sigma^2))
// with R from the diameter and depth (sagitta).
#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::deflect {

struct DomeOptions {
  double diameter_mm = 1000;
  double depth_mm = 120;             // sagitta at the rim
  double spacing_mm = 5;             // grid spacing of the mesh
  double ripple_amplitude_mm = 0;    // 0: none
  double ripple_wavelength_mm = 150;
  double ripple_angle_deg = 0;       // direction of the ripple's wave vector from +x
  double dent_depth_mm = 0;          // 0: none
  Eigen::Vector2d dent_center_mm = Eigen::Vector2d(200, -150);
  double dent_sigma_mm = 20;
  void Check() const;

  double SphereRadius() const;
  double Height(double x, double y) const;
  Eigen::Vector3d Normal(double x, double y) const;  // exact, unit, +Z side
};

mesh::TriMesh MakeDome(const DomeOptions& options);

}  // namespace anamorph::deflect
