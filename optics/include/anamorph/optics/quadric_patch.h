#pragma once
// An analytic surface piece: the zero set of a quadric F(x) = x'Ax + 2b'x + c
// in a local frame, clipped to a region of that frame. Every built-in shape
// (plane, disk, sphere, cap, paraboloid, cylinder, cone and their caps) is a
// few of these, so one exact double-precision intersector serves them all.
#include <Eigen/Geometry>
#include <limits>
#include <optional>

namespace anamorph::optics {

struct LocalClip {
  double z_min = -std::numeric_limits<double>::infinity();
  double z_max = std::numeric_limits<double>::infinity();
  double radial_max = std::numeric_limits<double>::infinity();  // sqrt(x^2 + y^2)
  double half_x = std::numeric_limits<double>::infinity();       // |x|
  double half_y = std::numeric_limits<double>::infinity();       // |y|
  bool Contains(const Eigen::Vector3d& p) const;
};

struct QuadricPatch {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();  // symmetric
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double c = 0;
  LocalClip clip;
  // The gradient of F points to the outside of the shape (F < 0 inside).

  // Places the patch; the inverse is kept, since every ray needs it.
  void SetWorldFromLocal(const Eigen::Affine3d& world_from_local);
  const Eigen::Affine3d& world_from_local() const { return world_from_local_; }

  // Smallest t in (t_min, t_max) with origin + t * direction on the patch.
  // Works in double precision in the local frame; direction need not be unit.
  std::optional<double> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                                  double t_max) const;
  // Unit outward normal at a world point on the patch.
  Eigen::Vector3d Normal(const Eigen::Vector3d& world_point) const;

 private:
  Eigen::Affine3d world_from_local_ = Eigen::Affine3d::Identity();
  Eigen::Affine3d local_from_world_ = Eigen::Affine3d::Identity();
  Eigen::Matrix3d normal_to_world_ = Eigen::Matrix3d::Identity();  // inverse transpose of the linear part
};

}  // namespace anamorph::optics
