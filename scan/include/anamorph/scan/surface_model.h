#pragma once
// The fitted mirror surface: a height field over the aperture in the mirror's
// own frame (origin near the aperture centre, +Z out of the reflective side):
//
//   h(x, y) = z0 + c s / (1 + sqrt(1 - (1 + k) c^2 s))        s = (x - x0)^2 + (y - y0)^2
//           + sum_j a_j Z_j((x - xc) / r_a, (y - yc) / r_a)   (zernike.h ordering)
//
// c = 1 / R is the signed vertex curvature (c > 0: centre of curvature on +Z),
// k the conic constant (0 = sphere, -1 = paraboloid). Normals are the analytic
// unit normals (-h_x, -h_y, 1) / |.|, never re-estimated from triangles.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace anamorph::scan {

struct SurfaceModel {
  Eigen::Isometry3d world_from_mirror = Eigen::Isometry3d::Identity();
  // Base conic.
  double x0 = 0, y0 = 0, z0 = 0;  // vertex, mm (mirror frame)
  double curvature = 0;           // c, 1/mm
  double conic = 0;               // k
  // Aperture and residual height field.
  double xc = 0, yc = 0;          // aperture centre, mm (mirror frame)
  double aperture_radius = 1;     // r_a, mm
  int zernike_order = -1;         // -1: no residual terms
  std::vector<double> zernike;    // a_j, mm, ZernikeCount(zernike_order) entries

  // Height, gradient and unit normal in the mirror frame.
  double BaseHeight(double x, double y) const;
  double Height(double x, double y) const;
  Eigen::Vector2d Gradient(double x, double y) const;
  Eigen::Vector3d Normal(double x, double y) const;
  // Heights (and gradients, if non-null) at many mirror-frame points (x, y) in
  // the rows of xy; faster than per-point calls.
  void Evaluate(const Eigen::MatrixX2d& xy, Eigen::VectorXd* h, Eigen::MatrixX2d* gradient) const;
  // Radius of the best-fit sphere (1/|c|; infinity for a plane).
  double SphereRadius() const;
  // Centre of the vertex sphere in the mirror frame.
  Eigen::Vector3d SphereCenter() const;
};

}  // namespace anamorph::scan
