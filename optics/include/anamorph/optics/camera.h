#pragma once
// Pinhole camera at the viewer's eye. Pixel (i, j) covers [i, i+1) x [j, j+1);
// its centre is (i + 0.5, j + 0.5); y grows downward.
#include <optional>

#include <Eigen/Geometry>

#include "anamorph/optics/ray.h"

namespace anamorph::optics {

struct CameraSpec {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::UnitX();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double fov_deg = 40;  // vertical field of view
  int width = 512, height = 512;
  void Check() const;
};

class Camera {
 public:
  explicit Camera(const CameraSpec& spec);
  Ray PixelRay(double x, double y) const;
  // Image position of a world point in front of the eye.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p) const;
  int width() const { return spec_.width; }
  int height() const { return spec_.height; }
  const CameraSpec& spec() const { return spec_; }
  // The camera's frame (unit vectors): the view direction, the image's right and up.
  const Eigen::Vector3d& forward() const { return forward_; }
  const Eigen::Vector3d& right() const { return right_; }
  const Eigen::Vector3d& up() const { return up_; }

 private:
  CameraSpec spec_;
  Eigen::Vector3d forward_, right_, up_;
  double tan_half_ = 0, aspect_ = 1;
};

}  // namespace anamorph::optics
