#pragma once
#include <Eigen/Geometry>

namespace anamorph::optics {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit length
};

}  // namespace anamorph::optics
