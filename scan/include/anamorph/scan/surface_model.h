#pragma once
// The fitted mirror surface: a height field over the aperture in the mirror's
// own frame (origin near the aperture centre, +Z out of the reflective side):
//
//   h(x, y) = z0 + c s / (1 + sqrt(1 - (1 + k) c^2 s))        s = (x - x0)^2 + (y - y0)^2
//           + sum_j a_j B_j(u, v)
//
// c = 1 / R is the signed vertex curvature (c > 0: centre of curvature on +Z),
// k the conic constant (0 = sphere, -1 = paraboloid). The residual basis B_j
// depends on the aperture:
//   round:     Zernike terms (zernike.h ordering and normalisation) on the
//              unit disk, u = (x - xc) / r_a, v = (y - yc) / r_a;
//   rectangle: Legendre terms (legendre.h) on the unit square,
//              (u hx, v hy) = Rot(-angle) (x - xc, y - yc), half sides hx, hy.
// Normals are the analytic unit normals (-h_x, -h_y, 1) / |.|, never
// re-estimated from triangles.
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
  // Aperture.
  std::string aperture = "round";  // "round" or "rectangle"
  double xc = 0, yc = 0;           // aperture centre, mm (mirror frame)
  double aperture_radius = 1;      // round: r_a; rectangle: half diagonal hypot(hx, hy)
  double half_x = 1, half_y = 1;   // rectangle half sides, mm
  double aperture_angle = 0;       // rectangle: angle of its x side from the mirror frame's x, rad
  // Residual height field.
  int residual_order = -1;         // -1: no residual terms
  std::vector<double> residual;    // a_j, mm, (order + 1)(order + 2) / 2 entries

  bool Round() const { return aperture != "rectangle"; }
  std::string Basis() const { return Round() ? "zernike" : "legendre"; }
  // Unit-aperture coordinates (u, v) of a mirror-frame point, their Jacobian
  // d(u, v) / d(x, y), and the inverse map.
  Eigen::Vector2d ToUnit(double x, double y) const;
  Eigen::Matrix2d UnitJacobian() const;
  Eigen::Vector2d FromUnit(double u, double v) const;
  // Inside the aperture (disk or rectangle), mirror frame.
  bool InAperture(double x, double y) const;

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
