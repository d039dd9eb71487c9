#include "anamorph/optics/camera.h"

#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {

void CameraSpec::Check() const {
  if (!eye.allFinite() || !look_at.allFinite() || !up.allFinite()) throw Error("viewer: eye, look_at and up must be finite");
  if ((look_at - eye).norm() == 0) throw Error("viewer.look_at equals viewer.eye: the viewer must look somewhere");
  if (!(fov_deg > 0 && fov_deg < 179)) throw Error("viewer.fov_deg = " + Str(fov_deg) + ": must be in (0, 179)");
  if (width < 8 || height < 8 || width > 16384 || height > 16384) {
    throw Error("render size " + std::to_string(width) + "x" + std::to_string(height) + ": each side must be in 8..16384");
  }
}

Camera::Camera(const CameraSpec& spec) : spec_(spec) {
  spec_.Check();
  forward_ = (spec.look_at - spec.eye).normalized();
  Eigen::Vector3d up = spec.up.normalized();
  if (std::abs(forward_.dot(up)) > 0.999) up = std::abs(forward_.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  right_ = forward_.cross(up).normalized();
  up_ = right_.cross(forward_);
  tan_half_ = std::tan(spec.fov_deg * M_PI / 360.0);
  aspect_ = double(spec.width) / spec.height;
}

Ray Camera::PixelRay(double x, double y) const {
  const double sx = (2 * x / spec_.width - 1) * tan_half_ * aspect_;
  const double sy = (1 - 2 * y / spec_.height) * tan_half_;
  return Ray{spec_.eye, (forward_ + sx * right_ + sy * up_).normalized()};
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = p - spec_.eye;
  const double z = q.dot(forward_);
  if (!(z > 0)) return std::nullopt;
  const double sx = q.dot(right_) / z, sy = q.dot(up_) / z;
  return Eigen::Vector2d((sx / (tan_half_ * aspect_) + 1) * spec_.width / 2, (1 - sy / tan_half_) * spec_.height / 2);
}

}  // namespace anamorph::optics
