#include "anamorph/optics/snell.h"

#include <gtest/gtest.h>

#include <cmath>

namespace anamorph::optics {
namespace {

constexpr double kRadiansPerDegree = M_PI / 180;

Eigen::Vector3d Incoming(double angle) { return Eigen::Vector3d(std::sin(angle), 0, -std::cos(angle)); }

TEST(Snell, RefractionObeysTheSineLawWhicheverWayTheNormalPoints) {
  const Eigen::Vector3d n(0, 0, 1);
  for (double angle : {0.0, 10.0, 35.0, 60.0, 89.0}) {
    const Eigen::Vector3d d = Incoming(angle * kRadiansPerDegree);
    for (const Eigen::Vector3d& normal : {n, Eigen::Vector3d(-n)}) {
      const auto t = Refract(d, normal, 1.0, 1.5);
      ASSERT_TRUE(t);
      const double sin_t = std::hypot(t->x(), t->y());
      EXPECT_NEAR(1.0 * std::sin(angle * kRadiansPerDegree), 1.5 * sin_t, 1e-12);
      EXPECT_LT(t->z(), 0);  // continues through the surface
      EXPECT_NEAR(t->norm(), 1.0, 1e-12);
    }
  }
}

TEST(Snell, TotalInternalReflectionStartsAtTheCriticalAngle) {
  const double critical = std::asin(1.0 / 1.5);
  const Eigen::Vector3d n(0, 0, 1);
  EXPECT_TRUE(Refract(Incoming(critical - 1e-6), n, 1.5, 1.0));
  EXPECT_FALSE(Refract(Incoming(critical + 1e-6), n, 1.5, 1.0));
  // Glass to water has a larger critical angle: 62.46 degrees.
  const double glass_water = std::asin(1.33 / 1.5);
  EXPECT_TRUE(Refract(Incoming(glass_water - 1e-6), n, 1.5, 1.33));
  EXPECT_FALSE(Refract(Incoming(glass_water + 1e-6), n, 1.5, 1.33));
}

TEST(Snell, ReflectionKeepsTheAngle) {
  const Eigen::Vector3d d = Incoming(30 * kRadiansPerDegree);
  const Eigen::Vector3d r = Reflect(d, Eigen::Vector3d(0, 0, -1));
  EXPECT_NEAR(r.x(), d.x(), 1e-15);
  EXPECT_NEAR(r.z(), -d.z(), 1e-15);
}

}  // namespace
}  // namespace anamorph::optics
