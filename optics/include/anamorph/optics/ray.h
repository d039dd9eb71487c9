#pragma once
#include <Eigen/Geometry>

#include <limits>

namespace anamorph::optics {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit length
};

// The part (t_min, t_max) of a ray's line origin + t direction: one entry of
// a batch of queries.
struct RaySegment {
  Ray ray;
  double t_min = 0;
  double t_max = std::numeric_limits<double>::infinity();
};

}  // namespace anamorph::optics
