#pragma once
#include <Eigen/Core>
#include <optional>

namespace anamorph::optics {

// Mirror reflection of unit `d` about unit normal `n` (either orientation).
Eigen::Vector3d Reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& n);

// Refraction of unit `d` from index n1 into n2 at unit normal `n` (either
// orientation), by Snell's law; nullopt means total internal reflection.
std::optional<Eigen::Vector3d> Refract(const Eigen::Vector3d& d, const Eigen::Vector3d& n, double n1, double n2);

}  // namespace anamorph::optics
