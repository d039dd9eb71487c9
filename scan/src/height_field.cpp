// Fold-over check of a fit frame and the choice of a frame without folds.
#include "anamorph/scan/height_field.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace anamorph::scan {
namespace {

// Frame coordinates of P (origin at the centroid, Z = axis).
Points InFrame(const Points& P, const Eigen::Vector3d& mean, const Eigen::Vector3d& axis) {
  Eigen::Vector3d ex = axis.unitOrthogonal();
  const Eigen::Vector3d ey = axis.cross(ex);
  Eigen::Matrix3d R;
  R.row(0) = ex.transpose(), R.row(1) = ey.transpose(), R.row(2) = axis.transpose();
  return (P.rowwise() - mean.transpose()) * R.transpose();
}

}  // namespace

FoldCheck CheckHeightField(const Points& Q, std::vector<char>* folded_points) {
  FoldCheck check;
  const Eigen::Index n = Q.rows();
  if (folded_points) folded_points->assign(n, 0);
  if (n < 8) return check;
  const Eigen::Vector2d lo = Q.leftCols(2).colwise().minCoeff().transpose();
  const Eigen::Vector2d hi = Q.leftCols(2).colwise().maxCoeff().transpose();
  const double area = std::max((hi - lo).prod(), 1e-6);
  const double cell = std::max(1.0, 4 * std::sqrt(area / n));
  const long long nx = static_cast<long long>((hi.x() - lo.x()) / cell) + 1;
  std::vector<long long> key(n);
  for (Eigen::Index i = 0; i < n; ++i)
    key[i] = static_cast<long long>((Q(i, 1) - lo.y()) / cell) * nx + static_cast<long long>((Q(i, 0) - lo.x()) / cell);
  std::vector<Eigen::Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return key[a] < key[b]; });
  const double gap_limit = std::max(2.0, 3 * cell), spread_limit = std::max(2.0, 6 * cell);
  std::vector<double> z;
  for (Eigen::Index a = 0; a < n;) {
    Eigen::Index b = a;
    while (b < n && key[order[b]] == key[order[a]]) ++b;
    const Eigen::Index m = b - a;
    if (m >= 8) {
      z.resize(m);
      for (Eigen::Index k = 0; k < m; ++k) z[k] = Q(order[a + k], 2);
      std::sort(z.begin(), z.end());
      const Eigen::Index side = std::max<Eigen::Index>(3, static_cast<Eigen::Index>(std::ceil(0.2 * m)));
      bool folded = z[static_cast<std::size_t>(0.9 * (m - 1))] - z[static_cast<std::size_t>(0.1 * (m - 1))] > spread_limit;
      for (Eigen::Index k = side - 1; !folded && k + side < m; ++k) folded = z[k + 1] - z[k] > gap_limit;
      ++check.cells;
      if (folded) {
        ++check.folded;
        if (folded_points)
          for (Eigen::Index k = a; k < b; ++k) (*folded_points)[order[k]] = 1;
      }
    }
    a = b;
  }
  return check;
}

FitAxis ChooseFitAxis(const Points& P, const Eigen::Vector3d& up, double max_folded_fraction) {
  // At most 50000 points (evenly strided) for the checks.
  const Eigen::Index n = P.rows(), step = std::max<Eigen::Index>(1, n / 50000);
  Points S((n + step - 1) / step, 3);
  for (Eigen::Index i = 0, r = 0; i < n; i += step) S.row(r++) = P.row(i);
  const Eigen::Vector3d mean = S.colwise().mean().transpose();
  const Points C = S.rowwise() - mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C.transpose() * C);
  auto facing = [&](Eigen::Vector3d a) { return a.dot(up) < 0 ? Eigen::Vector3d(-a) : a; };
  FitAxis result;
  const Eigen::Vector3d pca = facing(eig.eigenvectors().col(0));
  result.axis = pca;
  result.pca_folded_fraction = result.folded_fraction = CheckHeightField(InFrame(S, mean, pca)).Fraction();
  result.height_field = result.folded_fraction <= max_folded_fraction;
  if (result.height_field) return result;
  // Candidates are ranked: single-valued first, then the largest projected
  // area (the surface seen most face-on: gentlest slopes), else the fewest
  // folded cells. The projected area counts cells of a fixed size.
  const double cell = std::max(1e-3, (C.colwise().maxCoeff() - C.colwise().minCoeff()).norm() / 300);
  struct Candidate {
    Eigen::Vector3d axis;
    double folded = 1;
    long long area = 0;
  };
  auto evaluate = [&](const Eigen::Vector3d& a) {
    Candidate c{a};
    const Points Q = InFrame(S, mean, a);
    c.folded = CheckHeightField(Q).Fraction();
    std::vector<long long> keys(Q.rows());
    for (Eigen::Index i = 0; i < Q.rows(); ++i)
      keys[i] = (static_cast<long long>(std::floor(Q(i, 0) / cell)) << 32) ^
                (static_cast<long long>(std::floor(Q(i, 1) / cell)) & 0xffffffffLL);
    std::sort(keys.begin(), keys.end());
    c.area = std::unique(keys.begin(), keys.end()) - keys.begin();
    return c;
  };
  auto better = [&](const Candidate& a, const Candidate& b) {
    const bool a_ok = a.folded <= max_folded_fraction, b_ok = b.folded <= max_folded_fraction;
    if (a_ok != b_ok) return a_ok;
    if (a_ok) return a.area > b.area;
    return a.folded < b.folded || (a.folded == b.folded && a.area > b.area);
  };
  Candidate best = evaluate(pca);
  auto consider = [&](const Eigen::Vector3d& candidate) {
    if (!(candidate.norm() > 0.5)) return;
    const Candidate c = evaluate(facing(candidate.normalized()));
    if (better(c, best)) best = c;
  };
  consider(eig.eigenvectors().col(1));
  consider(eig.eigenvectors().col(2));
  consider(up);
  {
    // Best-fit sphere |p|^2 = 2 c . p + k (linear least squares).
    Eigen::MatrixXd A(C.rows(), 4);
    Eigen::VectorXd b(C.rows());
    for (Eigen::Index i = 0; i < C.rows(); ++i) {
      A.row(i) << 2 * C(i, 0), 2 * C(i, 1), 2 * C(i, 2), 1.0;
      b[i] = C.row(i).squaredNorm();
    }
    const Eigen::Vector4d s = A.colPivHouseholderQr().solve(b);
    consider(-s.head<3>());  // from the centre through the centroid (the origin of C)
  }
  const Eigen::Vector3d around = best.axis;
  const Eigen::Vector3d u = around.unitOrthogonal(), v = around.cross(u);
  for (double t : {10.0, 20.0, 30.0, 45.0})
    for (int k = 0; k < 8; ++k) {
      const double phi = 2 * M_PI * k / 8, r = t * M_PI / 180;
      consider(std::cos(r) * around + std::sin(r) * (std::cos(phi) * u + std::sin(phi) * v));
    }
  result.axis = best.axis;
  result.folded_fraction = best.folded;
  result.tilt_deg = std::acos(std::clamp(best.axis.dot(pca), -1.0, 1.0)) * 180 / M_PI;
  result.height_field = best.folded <= max_folded_fraction;
  return result;
}

}  // namespace anamorph::scan
