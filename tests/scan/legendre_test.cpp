#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "anamorph/scan/legendre.h"

namespace anamorph::scan {
namespace {

TEST(Legendre, OrderingAndValues) {
  int i, j;
  LegendreIJ(0, &i, &j);
  EXPECT_EQ(i + j, 0);
  LegendreIJ(1, &i, &j);
  EXPECT_EQ(i, 1);
  EXPECT_EQ(j, 0);
  LegendreIJ(4, &i, &j);  // degree 2: u^2, uv, v^2
  EXPECT_EQ(i, 1);
  EXPECT_EQ(j, 1);
  LegendreIJ(9, &i, &j);  // degree 3, last: v^3
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 3);
  EXPECT_EQ(LegendreCount(20), 231);
  const LegendreBasis b(3);
  std::vector<double> z(b.count());
  const double u = 0.3, v = -0.7;
  b.Evaluate(u, v, z.data());
  EXPECT_NEAR(z[0], 1.0, 1e-12);
  EXPECT_NEAR(z[1], std::sqrt(3.0) * u, 1e-12);
  EXPECT_NEAR(z[2], std::sqrt(3.0) * v, 1e-12);
  EXPECT_NEAR(z[3], std::sqrt(5.0) * (3 * u * u - 1) / 2, 1e-12);
  EXPECT_NEAR(z[4], 3.0 * u * v, 1e-12);
  EXPECT_NEAR(z[9], std::sqrt(7.0) * (5 * v * v * v - 3 * v) / 2, 1e-12);
}

TEST(Legendre, RmsNormalisedAndOrthogonalOnTheSquare) {
  const LegendreBasis b(8);
  const int M = b.count();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(M, M);
  std::vector<double> z(M);
  const int N = 300;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      b.Evaluate((i + 0.5) / N * 2 - 1, (j + 0.5) / N * 2 - 1, z.data());
      const Eigen::Map<Eigen::VectorXd> zz(z.data(), M);
      G += zz * zz.transpose();
    }
  G /= N * N;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(M, M)).cwiseAbs().maxCoeff(), 0.01);
}

TEST(Legendre, GradientMatchesFiniteDifferences) {
  const LegendreBasis b(12);
  const int M = b.count();
  std::vector<double> z(M), du(M), dv(M), zp(M), zm(M);
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.31, -0.52}, {-0.97, 0.99}}) {
    b.Evaluate(u, v, z.data(), du.data(), dv.data());
    const double h = 1e-6;
    b.Evaluate(u + h, v, zp.data());
    b.Evaluate(u - h, v, zm.data());
    for (int k = 0; k < M; ++k) EXPECT_NEAR(du[k], (zp[k] - zm[k]) / (2 * h), 1e-4 * std::max(1.0, std::abs(du[k]))) << k;
    b.Evaluate(u, v + h, zp.data());
    b.Evaluate(u, v - h, zm.data());
    for (int k = 0; k < M; ++k) EXPECT_NEAR(dv[k], (zp[k] - zm[k]) / (2 * h), 1e-4 * std::max(1.0, std::abs(dv[k]))) << k;
  }
}

}  // namespace
}  // namespace anamorph::scan
