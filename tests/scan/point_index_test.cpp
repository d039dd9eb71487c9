// PointIndex against brute force on random points: the same neighbours, in
// the same order, at the same squared distances.
#include "anamorph/scan/point_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace anamorph::scan {
namespace {

Points RandomPoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  Points P(n, 3);
  for (int i = 0; i < n; ++i) P.row(i) << u(rng), u(rng), 0.2 * u(rng);  // a thick sheet, like a scan
  return P;
}

// Indices of P sorted by squared distance to q (ties by index).
std::vector<int> ByDistance(const Points& P, const Eigen::Vector3d& q) {
  std::vector<int> order(static_cast<std::size_t>(P.rows()));
  std::iota(order.begin(), order.end(), 0);
  auto d2 = [&](int i) { return (P.row(i).transpose() - q).squaredNorm(); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d2(a) < d2(b); });
  return order;
}

TEST(PointIndex, NearestKNearestAndRadiusMatchBruteForce) {
  const Points P = RandomPoints(3000, 7);
  const PointIndex index(P);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-60, 60);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d q(u(rng), u(rng), 0.1 * u(rng));
    const std::vector<int> truth = ByDistance(P, q);
    auto d2 = [&](int i) { return (P.row(i).transpose() - q).squaredNorm(); };

    int nearest = -1;
    double nearest_d2 = -1;
    ASSERT_TRUE(index.Nearest(q, &nearest, &nearest_d2));
    EXPECT_EQ(nearest, truth[0]);
    EXPECT_NEAR(nearest_d2, d2(truth[0]), 1e-9);

    std::vector<int> k;
    std::vector<double> kd2;
    index.KNearest(q, 12, &k, &kd2);
    ASSERT_EQ(k.size(), 12u);
    for (int m = 0; m < 12; ++m) {
      EXPECT_EQ(k[m], truth[m]) << "neighbour " << m;
      EXPECT_NEAR(kd2[m], d2(truth[m]), 1e-9);
    }

    const double r = 4.0;
    std::vector<int> within;
    index.WithinRadius(q, r, &within);
    std::vector<int> expected;
    for (int i : truth)
      if (d2(i) <= r * r) expected.push_back(i);
    EXPECT_EQ(within, expected);

    index.WithinRadius(q, r, &within, 3);  // at most the three nearest inside the radius
    expected.resize(std::min<std::size_t>(expected.size(), 3));
    EXPECT_EQ(within, expected);
  }
}

TEST(PointIndex, FewerPointsThanAskedAndAnEmptyIndex) {
  const PointIndex two(RandomPoints(2, 3));
  std::vector<int> k;
  two.KNearest(Eigen::Vector3d::Zero(), 5, &k);
  EXPECT_EQ(k.size(), 2u);

  const PointIndex empty{Points(0, 3)};
  int i = 0;
  double d2 = 0;
  EXPECT_FALSE(empty.Nearest(Eigen::Vector3d::Zero(), &i, &d2));
  empty.KNearest(Eigen::Vector3d::Zero(), 3, &k);
  EXPECT_TRUE(k.empty());
  empty.WithinRadius(Eigen::Vector3d::Zero(), 10, &k);
  EXPECT_TRUE(k.empty());
}

}  // namespace
}  // namespace anamorph::scan
