#include "anamorph/scan/surface_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "residual_basis.h"

namespace anamorph::scan {
namespace {

// Sag of the conic and d(sag)/ds, s = squared distance from the vertex axis.
void ConicSag(double c, double k, double s, double* sag, double* dsag_ds) {
  const double q = (1 + k) * c * c;
  const double u = std::sqrt(std::max(1e-12, 1 - q * s));
  *sag = c * s / (1 + u);
  *dsag_ds = c / (1 + u) + c * s * q / (2 * u * (1 + u) * (1 + u));
}

}  // namespace

Eigen::Matrix2d SurfaceModel::UnitJacobian() const {
  if (Round()) return Eigen::Matrix2d::Identity() / aperture_radius;
  const double c = std::cos(aperture_angle), s = std::sin(aperture_angle);
  Eigen::Matrix2d J;
  J << c / half_x, s / half_x, -s / half_y, c / half_y;
  return J;
}

Eigen::Vector2d SurfaceModel::ToUnit(double x, double y) const { return UnitJacobian() * Eigen::Vector2d(x - xc, y - yc); }

Eigen::Vector2d SurfaceModel::FromUnit(double u, double v) const {
  return Eigen::Vector2d(xc, yc) + UnitJacobian().inverse() * Eigen::Vector2d(u, v);
}

bool SurfaceModel::InAperture(double x, double y) const {
  const Eigen::Vector2d uv = ToUnit(x, y);
  return Round() ? uv.squaredNorm() <= 1 : std::abs(uv.x()) <= 1 && std::abs(uv.y()) <= 1;
}

double SurfaceModel::BaseHeight(double x, double y) const {
  double sag, d;
  const double dx = x - x0, dy = y - y0;
  ConicSag(curvature, conic, dx * dx + dy * dy, &sag, &d);
  return z0 + sag;
}

double SurfaceModel::Height(double x, double y) const {
  Eigen::VectorXd h;
  Evaluate(Eigen::RowVector2d(x, y), &h, nullptr);
  return h[0];
}

Eigen::Vector2d SurfaceModel::Gradient(double x, double y) const {
  Eigen::VectorXd h;
  Eigen::MatrixX2d g;
  Evaluate(Eigen::RowVector2d(x, y), &h, &g);
  return g.row(0).transpose();
}

Eigen::Vector3d SurfaceModel::Normal(double x, double y) const {
  const Eigen::Vector2d g = Gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double SurfaceModel::SphereRadius() const {
  return curvature == 0 ? std::numeric_limits<double>::infinity() : 1.0 / std::abs(curvature);
}

Eigen::Vector3d SurfaceModel::SphereCenter() const {
  if (curvature == 0) return Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  return Eigen::Vector3d(x0, y0, z0 + 1.0 / curvature);
}

void SurfaceModel::Evaluate(const Eigen::MatrixX2d& xy, Eigen::VectorXd* h, Eigen::MatrixX2d* gradient) const {
  const Eigen::Index n = xy.rows();
  h->resize(n);
  if (gradient) gradient->resize(n, 2);
  const ResidualBasis basis(Round(), std::max(residual_order, 0));
  const Eigen::Matrix2d J = UnitJacobian();
  std::vector<double> z(basis.count()), zu(basis.count()), zv(basis.count());
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = xy(i, 0), y = xy(i, 1);
    double sag, d;
    const double dx = x - x0, dy = y - y0;
    ConicSag(curvature, conic, dx * dx + dy * dy, &sag, &d);
    double value = z0 + sag, gx = 2 * dx * d, gy = 2 * dy * d;
    if (residual_order >= 0) {
      const Eigen::Vector2d uv = J * Eigen::Vector2d(x - xc, y - yc);
      basis.Evaluate(uv.x(), uv.y(), z.data(), gradient ? zu.data() : nullptr, gradient ? zv.data() : nullptr);
      double du = 0, dv = 0;
      for (int j = 0; j < basis.count(); ++j) {
        value += residual[j] * z[j];
        if (gradient) du += residual[j] * zu[j], dv += residual[j] * zv[j];
      }
      // Chain rule: d/dx = du/dx d/du + dv/dx d/dv.
      gx += J(0, 0) * du + J(1, 0) * dv;
      gy += J(0, 1) * du + J(1, 1) * dv;
    }
    (*h)[i] = value;
    if (gradient) gradient->row(i) << gx, gy;
  }
}

}  // namespace anamorph::scan
