// Disk or rectangle from the footprint of the mirror points.
#include "anamorph/scan/aperture.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"

namespace anamorph::scan {
namespace {

// 0.1 % / 99.9 % extents of the points along the axes rotated by `angle`.
void Extents(const Eigen::MatrixX2d& xy, double angle, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  const double c = std::cos(angle), s = std::sin(angle);
  std::vector<double> a(xy.rows()), b(xy.rows());
  for (Eigen::Index i = 0; i < xy.rows(); ++i) {
    a[i] = c * xy(i, 0) + s * xy(i, 1);
    b[i] = -s * xy(i, 0) + c * xy(i, 1);
  }
  *lo = Eigen::Vector2d(Quantile(a, 0.001), Quantile(b, 0.001));
  *hi = Eigen::Vector2d(Quantile(a, 0.999), Quantile(b, 0.999));
}

// Fraction of the grid cells whose centre satisfies `inside` that hold a point.
template <typename Inside>
double Coverage(const std::unordered_set<long long>& occupied, double cell, const Eigen::Vector2d& lo,
                const Eigen::Vector2d& hi, Inside inside) {
  long long total = 0, hit = 0;
  for (long long ix = static_cast<long long>(std::floor(lo.x() / cell)); ix * cell <= hi.x(); ++ix)
    for (long long iy = static_cast<long long>(std::floor(lo.y() / cell)); iy * cell <= hi.y(); ++iy) {
      if (!inside((ix + 0.5) * cell, (iy + 0.5) * cell)) continue;
      ++total;
      if (occupied.count(((ix + (1LL << 30)) << 31) | (iy + (1LL << 30)))) ++hit;
    }
  return total ? static_cast<double>(hit) / total : 0.0;
}

}  // namespace

void ApertureOptions::Check() const {
  if (shape != "auto" && shape != "round" && shape != "rectangle")
    throw Error("aperture.shape = '" + shape + "': must be auto, round or rectangle");
  if (!(radius_mm >= 0)) throw Error("aperture.radius_mm = " + std::to_string(radius_mm) + ": must be >= 0");
}

Aperture FitAperture(const Eigen::MatrixX2d& xy, const ApertureOptions& o) {
  o.Check();
  const Eigen::Index n = xy.rows();
  if (n < 10) throw Error("aperture: only " + std::to_string(n) + " points on the mirror (need >= 10)");
  Aperture a;
  // Disk.
  a.disk_center = o.center.allFinite() ? o.center : Eigen::Vector2d(xy.colwise().mean().transpose());
  if (o.radius_mm > 0) {
    a.radius_mm = o.radius_mm;
  } else {
    std::vector<double> r(n);
    for (Eigen::Index i = 0; i < n; ++i) r[i] = (xy.row(i).transpose() - a.disk_center).norm();
    a.radius_mm = Quantile(r, 0.999);
  }
  // Rectangle: smallest quantile box over orientations (1 deg, then 0.1 deg),
  // searched on at most 20000 points.
  Eigen::MatrixX2d sample = xy;
  if (n > 20000) {
    sample.resize(20000, 2);
    for (Eigen::Index i = 0; i < 20000; ++i) sample.row(i) = xy.row(i * n / 20000);
  }
  auto area = [&](double angle) {
    Eigen::Vector2d lo, hi;
    Extents(sample, angle, &lo, &hi);
    return (hi - lo).prod();
  };
  double best = 0, best_area = area(0);
  for (int d = 1; d < 90; ++d)
    if (const double s = area(d * M_PI / 180); s < best_area) best_area = s, best = d * M_PI / 180;
  const double coarse = best;
  for (int d = -10; d <= 10; ++d) {
    const double angle = coarse + d * M_PI / 1800;
    if (const double s = area(angle); s < best_area) best_area = s, best = angle;
  }
  a.angle = std::fmod(best + M_PI, M_PI / 2);
  Eigen::Vector2d lo, hi;
  Extents(xy, a.angle, &lo, &hi);
  a.half_x_mm = (hi.x() - lo.x()) / 2, a.half_y_mm = (hi.y() - lo.y()) / 2;
  const double c = std::cos(a.angle), s = std::sin(a.angle);
  const Eigen::Vector2d mid = (lo + hi) / 2;
  a.rect_center = Eigen::Vector2d(c * mid.x() - s * mid.y(), s * mid.x() + c * mid.y());
  // Coverage of both on one grid.
  const double cell = std::max(a.radius_mm, std::hypot(a.half_x_mm, a.half_y_mm)) / 30;
  std::unordered_set<long long> occupied;
  for (Eigen::Index i = 0; i < n; ++i) {
    const long long ix = static_cast<long long>(std::floor(xy(i, 0) / cell)) + (1LL << 30);
    const long long iy = static_cast<long long>(std::floor(xy(i, 1) / cell)) + (1LL << 30);
    occupied.insert((ix << 31) | iy);
  }
  const Eigen::Vector2d R = Eigen::Vector2d::Constant(a.radius_mm);
  a.disk_coverage = Coverage(occupied, cell, a.disk_center - R, a.disk_center + R, [&](double x, double y) {
    return (Eigen::Vector2d(x, y) - a.disk_center).norm() <= a.radius_mm;
  });
  const Eigen::Vector2d D = Eigen::Vector2d::Constant(std::hypot(a.half_x_mm, a.half_y_mm));
  a.rect_coverage = Coverage(occupied, cell, a.rect_center - D, a.rect_center + D, [&](double x, double y) {
    const Eigen::Vector2d d(x - a.rect_center.x(), y - a.rect_center.y());
    return std::abs(c * d.x() + s * d.y()) <= a.half_x_mm && std::abs(-s * d.x() + c * d.y()) <= a.half_y_mm;
  });
  const bool rectangle = o.shape == "rectangle" ||
                         (o.shape == "auto" && a.rect_coverage >= 0.85 && a.rect_coverage - a.disk_coverage >= 0.15);
  a.shape = rectangle ? "rectangle" : "round";
  a.center = rectangle ? a.rect_center : a.disk_center;
  return a;
}

}  // namespace anamorph::scan
