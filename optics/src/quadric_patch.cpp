#include "anamorph/optics/quadric_patch.h"

#include <cmath>

namespace anamorph::optics {

bool LocalClip::Contains(const Eigen::Vector3d& p) const {
  return p.z() >= z_min && p.z() <= z_max && std::abs(p.x()) <= half_x && std::abs(p.y()) <= half_y &&
         p.x() * p.x() + p.y() * p.y() <= radial_max * radial_max;
}

void QuadricPatch::SetWorldFromLocal(const Eigen::Affine3d& world_from_local) {
  world_from_local_ = world_from_local;
  local_from_world_ = world_from_local.inverse();
  normal_to_world_ = world_from_local.linear().inverse().transpose();
}

std::optional<double> QuadricPatch::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                              double t_min, double t_max) const {
  const Eigen::Vector3d o = local_from_world_ * origin;
  const Eigen::Vector3d d = local_from_world_.linear() * direction;  // same t in both frames
  const Eigen::Vector3d Ad = A * d;
  const double qa = d.dot(Ad);
  const double qb = o.dot(Ad) + b.dot(d);  // half the linear coefficient
  const double qc = o.dot(A * o) + 2 * b.dot(o) + c;
  double roots[2];
  int count = 0;
  const double scale = std::abs(qa) + std::abs(qb) + 1e-300;
  if (std::abs(qa) <= 1e-14 * scale) {
    if (qb == 0) return std::nullopt;
    roots[count++] = -qc / (2 * qb);
  } else {
    const double discriminant = qb * qb - qa * qc;
    if (discriminant < 0) return std::nullopt;
    // Numerically stable pair (no cancellation between qb and the root).
    const double q = -(qb + std::copysign(std::sqrt(discriminant), qb));
    double r0 = q / qa, r1 = q != 0 ? qc / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    roots[count++] = r0;
    roots[count++] = r1;
  }
  for (int i = 0; i < count; ++i) {
    const double t = roots[i];
    if (t > t_min && t < t_max && clip.Contains(o + t * d)) return t;
  }
  return std::nullopt;
}

Eigen::Vector3d QuadricPatch::Normal(const Eigen::Vector3d& world_point) const {
  const Eigen::Vector3d p = local_from_world_ * world_point;
  const Eigen::Vector3d gradient = A * p + b;
  return (normal_to_world_ * gradient).normalized();
}

}  // namespace anamorph::optics
