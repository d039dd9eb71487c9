// The fit on its own: aperture shape from the footprint, and the residual
// basis that goes with it, on points sampled here.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/aperture.h"
#include "anamorph/scan/fit.h"

namespace anamorph::scan {
namespace {

// Points uniform over a disk (optionally only the azimuths |phi| <= max_phi)
// or over a w x d rectangle turned by `angle`.
Eigen::MatrixX2d Disk(int n, double r, double max_phi = M_PI) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  Eigen::MatrixX2d xy(n, 2);
  for (int i = 0; i < n; ++i) {
    const double rr = r * std::sqrt(U(rng)), phi = (2 * U(rng) - 1) * max_phi;
    xy.row(i) << 5 + rr * std::cos(phi), -7 + rr * std::sin(phi);
  }
  return xy;
}

Eigen::MatrixX2d Rectangle(int n, double w, double d, double angle) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  Eigen::MatrixX2d xy(n, 2);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int i = 0; i < n; ++i) {
    const double a = w * U(rng), b = d * U(rng);
    xy.row(i) << 10 + c * a - s * b, 20 + s * a + c * b;
  }
  return xy;
}

TEST(ScanAperture, RoundRectangleAndIncompleteDisk) {
  const Aperture disk = FitAperture(Disk(50000, 150));
  EXPECT_EQ(disk.shape, "round");
  EXPECT_NEAR(disk.radius_mm, 150, 1);
  EXPECT_NEAR(disk.center.x(), 5, 1);
  EXPECT_GT(disk.disk_coverage, 0.95);
  const Aperture rect = FitAperture(Rectangle(50000, 240, 160, 0.35));
  EXPECT_EQ(rect.shape, "rectangle");
  EXPECT_NEAR(2 * rect.half_x_mm, 240, 1);
  EXPECT_NEAR(2 * rect.half_y_mm, 160, 1);
  EXPECT_NEAR(rect.angle, 0.35, 0.01);
  EXPECT_NEAR(rect.center.x(), 10, 0.5);
  EXPECT_NEAR(rect.center.y(), 20, 0.5);
  // A disk missing a third (one scan sector lost) stays round.
  const Aperture part = FitAperture(Disk(50000, 150, 2 * M_PI / 3));
  std::cout << "incomplete disk: coverage disk " << part.disk_coverage << ", rectangle " << part.rect_coverage << "\n";
  EXPECT_EQ(part.shape, "round");
  // Forced shapes.
  ApertureOptions force;
  force.shape = "rectangle";
  EXPECT_EQ(FitAperture(Disk(20000, 150), force).shape, "rectangle");
  force.shape = "round";
  EXPECT_EQ(FitAperture(Rectangle(20000, 240, 160, 0), force).shape, "round");
  force.shape = "oval";
  EXPECT_THROW(FitAperture(Disk(100, 1), force), Error);
}

TEST(ScanFit, RectangularSaddleUsesLegendre) {
  // z = (x^2 - y^2) / 3000 + ripple over a 240 x 160 mm rectangle, 0.2 mm noise.
  std::mt19937 rng(5);
  std::normal_distribution<double> G(0, 0.2);
  const Eigen::MatrixX2d xy = Rectangle(150000, 240, 160, 0.2);
  auto truth = [](double x, double y) { return (x * x - y * y) / 3000 + 0.03 * std::cos(2 * M_PI * std::hypot(x, y) / 100); };
  Points P(xy.rows(), 3);
  for (Eigen::Index i = 0; i < xy.rows(); ++i) P.row(i) << xy(i, 0), xy(i, 1), truth(xy(i, 0), xy(i, 1)) + G(rng);
  FitSummary s;
  const SurfaceModel m = FitSurface(P, FitOptions{}, &s);
  EXPECT_EQ(s.aperture, "rectangle");
  EXPECT_EQ(s.basis, "legendre");
  // Height and normal error against the truth on a grid 5 mm inside the rectangle.
  double sse = 0, angle_sum = 0;
  int n = 0;
  const double c = std::cos(0.2), sn = std::sin(0.2);
  for (double a = -115; a <= 115; a += 5)
    for (double b = -75; b <= 75; b += 5) {
      const Eigen::Vector3d w(10 + c * a - sn * b, 20 + sn * a + c * b, 0);
      const Eigen::Vector3d q = m.world_from_mirror.inverse() * Eigen::Vector3d(w.x(), w.y(), truth(w.x(), w.y()));
      const double h = m.Height(q.x(), q.y());
      const Eigen::Vector3d model_point = m.world_from_mirror * Eigen::Vector3d(q.x(), q.y(), h);
      sse += std::pow(model_point.z() - truth(w.x(), w.y()), 2);
      const double gx = 2 * w.x() / 3000 - 0.03 * 2 * M_PI / 100 * std::sin(2 * M_PI * std::hypot(w.x(), w.y()) / 100) * w.x() / std::hypot(w.x(), w.y());
      const double gy = -2 * w.y() / 3000 - 0.03 * 2 * M_PI / 100 * std::sin(2 * M_PI * std::hypot(w.x(), w.y()) / 100) * w.y() / std::hypot(w.x(), w.y());
      const Eigen::Vector3d nt = Eigen::Vector3d(-gx, -gy, 1).normalized();
      const Eigen::Vector3d nm = m.world_from_mirror.linear() * m.Normal(q.x(), q.y());
      angle_sum += std::acos(std::clamp(nt.dot(nm), -1.0, 1.0)) * 180 / M_PI;
      ++n;
    }
  const double rms = std::sqrt(sse / n), mean_deg = angle_sum / n;
  std::cout << "rectangle fit: legendre order " << s.residual_order << ", height rms " << rms << " mm, normal mean "
            << mean_deg << " deg\n";
  EXPECT_LE(rms, 0.05);
  EXPECT_LE(mean_deg, 0.05);
}

}  // namespace
}  // namespace anamorph::scan
