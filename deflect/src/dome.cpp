#include "anamorph/deflect/dome.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "anamorph/mesh/error.h"

namespace anamorph::deflect {

void DomeOptions::Check() const {
  auto positive = [](const char* field, double v) {
    if (!(v > 0) || !std::isfinite(v)) throw Error(std::string("dome.") + field + " = " + Str(v) + ": must be > 0");
  };
  positive("diameter_mm", diameter_mm);
  positive("depth_mm", depth_mm);
  positive("spacing_mm", spacing_mm);
  positive("ripple_wavelength_mm", ripple_wavelength_mm);
  positive("dent_sigma_mm", dent_sigma_mm);
  if (depth_mm >= diameter_mm / 2) throw Error("dome.depth_mm = " + Str(depth_mm) + ": must be < diameter_mm / 2 (a cap, not a hemisphere)");
  if (spacing_mm > diameter_mm / 8) throw Error("dome.spacing_mm = " + Str(spacing_mm) + ": must be <= diameter_mm / 8");
  if (!(ripple_amplitude_mm >= 0) || !(dent_depth_mm >= 0))
    throw Error("dome.ripple_amplitude_mm / dent_depth_mm = " + Str(ripple_amplitude_mm) + " / " + Str(dent_depth_mm) + ": must be >= 0");
}

double DomeOptions::SphereRadius() const {
  const double a = diameter_mm / 2;
  return (a * a + depth_mm * depth_mm) / (2 * depth_mm);
}

double DomeOptions::Height(double x, double y) const {
  const double R = SphereRadius();
  const double k = 2 * std::numbers::pi / ripple_wavelength_mm, a = ripple_angle_deg * std::numbers::pi / 180;
  const double u = x * std::cos(a) + y * std::sin(a);
  const double dx = x - dent_center_mm.x(), dy = y - dent_center_mm.y();
  return R - std::sqrt(R * R - x * x - y * y) + ripple_amplitude_mm * std::sin(k * u) -
         dent_depth_mm * std::exp(-(dx * dx + dy * dy) / (2 * dent_sigma_mm * dent_sigma_mm));
}

Eigen::Vector3d DomeOptions::Normal(double x, double y) const {
  const double R = SphereRadius();
  const double k = 2 * std::numbers::pi / ripple_wavelength_mm, a = ripple_angle_deg * std::numbers::pi / 180;
  const double u = x * std::cos(a) + y * std::sin(a);
  const double s = std::sqrt(R * R - x * x - y * y);
  const double ripple = ripple_amplitude_mm * k * std::cos(k * u);
  const double dx = x - dent_center_mm.x(), dy = y - dent_center_mm.y(), s2 = dent_sigma_mm * dent_sigma_mm;
  const double dent = dent_depth_mm * std::exp(-(dx * dx + dy * dy) / (2 * s2)) / s2;  // d/dx of -dent = dent * dx
  const double hx = x / s + ripple * std::cos(a) + dent * dx;
  const double hy = y / s + ripple * std::sin(a) + dent * dy;
  return Eigen::Vector3d(-hx, -hy, 1).normalized();
}

mesh::TriMesh MakeDome(const DomeOptions& o) {
  o.Check();
  const double a = o.diameter_mm / 2, h = o.spacing_mm;
  const int n = static_cast<int>(std::floor(a / h));
  const int side = 2 * n + 1;
  std::vector<int> index(static_cast<size_t>(side) * side, -1);
  std::vector<Eigen::Vector3d> vertices, normals;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const double x = (i - n) * h, y = (j - n) * h;
      if (x * x + y * y > a * a * (1 + 1e-12)) continue;
      index[static_cast<size_t>(j) * side + i] = static_cast<int>(vertices.size());
      vertices.emplace_back(x, y, o.Height(x, y));
      normals.push_back(o.Normal(x, y));
    }
  std::vector<Eigen::Vector3i> faces;
  for (int j = 0; j + 1 < side; ++j)
    for (int i = 0; i + 1 < side; ++i) {
      const int v00 = index[static_cast<size_t>(j) * side + i], v10 = index[static_cast<size_t>(j) * side + i + 1];
      const int v01 = index[static_cast<size_t>(j + 1) * side + i], v11 = index[static_cast<size_t>(j + 1) * side + i + 1];
      if (v00 >= 0 && v10 >= 0 && v11 >= 0) faces.emplace_back(v00, v10, v11);
      if (v00 >= 0 && v11 >= 0 && v01 >= 0) faces.emplace_back(v00, v11, v01);
    }
  mesh::TriMesh m;
  m.V.resize(static_cast<int>(vertices.size()), 3);
  m.N.resize(static_cast<int>(vertices.size()), 3);
  for (int v = 0; v < m.V.rows(); ++v) m.V.row(v) = vertices[v], m.N.row(v) = normals[v];
  m.F.resize(static_cast<int>(faces.size()), 3);
  for (int f = 0; f < m.F.rows(); ++f) m.F.row(f) = faces[f];
  return m;
}

}  // namespace anamorph::deflect
