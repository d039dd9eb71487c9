#include "anamorph/optics/snell.h"

#include <cmath>

namespace anamorph::optics {

Eigen::Vector3d Reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& n) { return d - 2 * d.dot(n) * n; }

std::optional<Eigen::Vector3d> Refract(const Eigen::Vector3d& d, const Eigen::Vector3d& n_any, double n1, double n2) {
  const Eigen::Vector3d n = d.dot(n_any) > 0 ? Eigen::Vector3d(-n_any) : n_any;  // against the ray
  const double eta = n1 / n2;
  const double cos_i = std::min(1.0, -d.dot(n));
  const double sin2_t = eta * eta * std::max(0.0, 1 - cos_i * cos_i);
  if (sin2_t > 1) return std::nullopt;
  const double cos_t = std::sqrt(1 - sin2_t);
  return (eta * d + (eta * cos_i - cos_t) * n).normalized();
}

}  // namespace anamorph::optics
