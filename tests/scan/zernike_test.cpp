#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "anamorph/scan/zernike.h"

namespace anamorph::scan {
namespace {

TEST(Zernike, OsaOrderingAndValues) {
  int n, m;
  ZernikeNm(4, &n, &m);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(m, 0);
  ZernikeNm(12, &n, &m);
  EXPECT_EQ(n, 4);
  EXPECT_EQ(m, 0);
  EXPECT_EQ(ZernikeCount(20), 231);
  const ZernikeBasis b(4);
  std::vector<double> z(b.count());
  const double u = 0.3, v = -0.4, r2 = u * u + v * v;
  b.Evaluate(u, v, z.data());
  EXPECT_NEAR(z[0], 1.0, 1e-12);
  EXPECT_NEAR(z[2], 2 * u, 1e-12);                             // tilt x: 2 rho cos
  EXPECT_NEAR(z[4], std::sqrt(3.0) * (2 * r2 - 1), 1e-12);     // defocus
  EXPECT_NEAR(z[12], std::sqrt(5.0) * (6 * r2 * r2 - 6 * r2 + 1), 1e-12);  // spherical
}

TEST(Zernike, RmsNormalisedAndOrthogonalOnTheDisk) {
  const ZernikeBasis b(6);
  const int M = b.count();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(M, M);
  std::vector<double> z(M);
  int count = 0;
  const int N = 400;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const double u = (i + 0.5) / N * 2 - 1, v = (j + 0.5) / N * 2 - 1;
      if (u * u + v * v > 1) continue;
      b.Evaluate(u, v, z.data());
      const Eigen::Map<Eigen::VectorXd> zz(z.data(), M);
      G += zz * zz.transpose();
      ++count;
    }
  G /= count;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(M, M)).cwiseAbs().maxCoeff(), 0.02);
}

TEST(Zernike, GradientMatchesFiniteDifferences) {
  const ZernikeBasis b(10);
  const int M = b.count();
  std::vector<double> z(M), du(M), dv(M), zp(M), zm(M);
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.31, -0.52}, {-0.7, 0.1}}) {
    b.Evaluate(u, v, z.data(), du.data(), dv.data());
    const double h = 1e-6;
    b.Evaluate(u + h, v, zp.data());
    b.Evaluate(u - h, v, zm.data());
    for (int j = 0; j < M; ++j) EXPECT_NEAR(du[j], (zp[j] - zm[j]) / (2 * h), 1e-5) << j;
    b.Evaluate(u, v + h, zp.data());
    b.Evaluate(u, v - h, zm.data());
    for (int j = 0; j < M; ++j) EXPECT_NEAR(dv[j], (zp[j] - zm[j]) / (2 * h), 1e-5) << j;
  }
}

}  // namespace
}  // namespace anamorph::scan
