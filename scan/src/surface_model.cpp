#include "anamorph/scan/surface_model.h"

#include <cmath>
#include <limits>

#include "anamorph/scan/zernike.h"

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

double SurfaceModel::BaseHeight(double x, double y) const {
  double sag, d;
  const double dx = x - x0, dy = y - y0;
  ConicSag(curvature, conic, dx * dx + dy * dy, &sag, &d);
  return z0 + sag;
}

double SurfaceModel::Height(double x, double y) const {
  double h = BaseHeight(x, y);
  if (zernike_order >= 0) {
    const ZernikeBasis basis(zernike_order);  // cheap relative to callers that need many points? see MirrorMesh
    std::vector<double> z(basis.count());
    basis.Evaluate((x - xc) / aperture_radius, (y - yc) / aperture_radius, z.data());
    for (int j = 0; j < basis.count(); ++j) h += zernike[j] * z[j];
  }
  return h;
}

Eigen::Vector2d SurfaceModel::Gradient(double x, double y) const {
  double sag, d;
  const double dx = x - x0, dy = y - y0;
  ConicSag(curvature, conic, dx * dx + dy * dy, &sag, &d);
  Eigen::Vector2d g(2 * dx * d, 2 * dy * d);
  if (zernike_order >= 0) {
    const ZernikeBasis basis(zernike_order);
    std::vector<double> z(basis.count()), zu(basis.count()), zv(basis.count());
    basis.Evaluate((x - xc) / aperture_radius, (y - yc) / aperture_radius, z.data(), zu.data(), zv.data());
    for (int j = 0; j < basis.count(); ++j) {
      g.x() += zernike[j] * zu[j] / aperture_radius;
      g.y() += zernike[j] * zv[j] / aperture_radius;
    }
  }
  return g;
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

}  // namespace anamorph::scan

namespace anamorph::scan {

void SurfaceModel::Evaluate(const Eigen::MatrixX2d& xy, Eigen::VectorXd* h, Eigen::MatrixX2d* gradient) const {
  const Eigen::Index n = xy.rows();
  h->resize(n);
  if (gradient) gradient->resize(n, 2);
  const int order = std::max(zernike_order, 0);
  const ZernikeBasis basis(order);
  std::vector<double> z(basis.count()), zu(basis.count()), zv(basis.count());
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = xy(i, 0), y = xy(i, 1);
    double sag, d;
    const double dx = x - x0, dy = y - y0;
    ConicSag(curvature, conic, dx * dx + dy * dy, &sag, &d);
    double value = z0 + sag, gx = 2 * dx * d, gy = 2 * dy * d;
    if (zernike_order >= 0) {
      basis.Evaluate((x - xc) / aperture_radius, (y - yc) / aperture_radius, z.data(),
                     gradient ? zu.data() : nullptr, gradient ? zv.data() : nullptr);
      for (int j = 0; j < basis.count(); ++j) {
        value += zernike[j] * z[j];
        if (gradient) {
          gx += zernike[j] * zu[j] / aperture_radius;
          gy += zernike[j] * zv[j] / aperture_radius;
        }
      }
    }
    (*h)[i] = value;
    if (gradient) gradient->row(i) << gx, gy;
  }
}

}  // namespace anamorph::scan
