#include "circle_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

namespace anamorph::scan::internal {

void FitCircle(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* c, double* r) {
  double rr = 0;
  for (const auto& p : pts) rr += (p - *c).norm();
  rr /= static_cast<double>(pts.size());
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
      const Eigen::Vector2d d = p - *c;
      const double len = std::max(d.norm(), 1e-9);
      const Eigen::Vector3d J(-d.x() / len, -d.y() / len, -1);
      JtJ += J * J.transpose();
      Jtr += J * (len - rr);
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    *c += step.head<2>();
    rr += step.z();
    if (step.norm() < 1e-7) break;
  }
  *r = rr;
}

namespace {

// Circle through three points; false when they are (nearly) in a line.
bool Circumcircle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, Eigen::Vector2d* centre,
                  double* r) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  if (!(std::abs(d) > 1e-9 * (ab2 + ac2))) return false;
  const Eigen::Vector2d u((ac.y() * ab2 - ab.y() * ac2) / d, (ab.x() * ac2 - ac.x() * ab2) / d);
  *centre = a + u;
  *r = u.norm();
  return true;
}

}  // namespace

bool BoundaryCircle(const std::vector<Eigen::Vector2d>& edge, const std::vector<Eigen::Vector2d>& footprint, double tol,
                    Eigen::Vector2d* c, double* r) {
  const int n = static_cast<int>(edge.size());
  if (n < 3) return false;
  // A subset of the footprint is enough to test containment at 1 %.
  std::vector<Eigen::Vector2d> probe;
  const std::size_t stride = std::max<std::size_t>(1, footprint.size() / 4000);
  for (std::size_t k = 0; k < footprint.size(); k += stride) probe.push_back(footprint[k]);
  const std::size_t allowed_outside = probe.size() / 100;
  // A rim is no wider than the footprint it bounds: twice its reach from the
  // footprint's centroid. Wider circles fit the straight cut edges.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : probe) centroid += p;
  centroid /= static_cast<double>(std::max<std::size_t>(probe.size(), 1));
  double reach = 0;
  for (const auto& p : probe) reach = std::max(reach, (p - centroid).norm());
  const double max_radius = 2 * reach + tol;
  std::mt19937 rng(12345u);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int best = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    Eigen::Vector2d cc;
    double rr = 0;
    if (!Circumcircle(edge[i], edge[j], edge[k], &cc, &rr) || rr > max_radius) continue;
    int inliers = 0;
    for (const auto& p : edge)
      if (std::abs((p - cc).norm() - rr) < tol) ++inliers;
    if (inliers <= best) continue;
    std::size_t outside = 0;
    for (const auto& p : probe)
      if ((p - cc).norm() > rr + tol && ++outside > allowed_outside) break;
    if (outside > allowed_outside) continue;
    best = inliers, *c = cc, *r = rr;
  }
  if (best < 3) return false;
  std::vector<Eigen::Vector2d> kept;
  for (const auto& p : edge)
    if (std::abs((p - *c).norm() - *r) < tol) kept.push_back(p);
  FitCircle(kept, c, r);
  return *r > 0 && *r <= max_radius;
}

}  // namespace anamorph::scan::internal
