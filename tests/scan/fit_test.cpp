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

// Distance along the true normal and normal angle between the model and a
// true surface point w with unit normal n (world frame).
void ModelError(const SurfaceModel& m, const Eigen::Vector3d& w, const Eigen::Vector3d& n, double* distance,
                double* angle_deg) {
  const Eigen::Vector3d q = m.world_from_mirror.inverse() * w;
  const Eigen::Vector3d p = m.world_from_mirror * Eigen::Vector3d(q.x(), q.y(), m.Height(q.x(), q.y()));
  *distance = (p - w).dot(n);
  const Eigen::Vector3d nm = m.world_from_mirror.linear() * m.Normal(q.x(), q.y());
  *angle_deg = std::acos(std::clamp(std::abs(nm.dot(n)), -1.0, 1.0)) * 180 / M_PI;
}

TEST(ScanFit, StripFoldingAlongItsThinAxisIsFittedInABetterFrame) {
  // A 30 mm wide strip bent to a cylinder (R = 100 mm, +-50 deg): its
  // least-variance axis is the cylinder axis, along which it is seen edge-on.
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> G(0, 0.05);
  const double R = 100, span = 50 * M_PI / 180;
  Points P(60000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double phi = span * U(rng), y = 15 * U(rng);
    P.row(i) << R * std::sin(phi) + G(rng), y + G(rng), R * (1 - std::cos(phi)) + G(rng);
  }
  FitSummary s;
  const SurfaceModel m = FitSurface(P, FitOptions{}, &s);
  for (const auto& w : s.warnings) std::cout << "warning: " << w << "\n";
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("folds over along its least-variance axis"), std::string::npos);
  EXPECT_TRUE(s.height_field);
  EXPECT_NEAR(s.frame_tilt_deg, 90, 1);
  EXPECT_LE(s.folded_fraction, 0.02);
  double sse = 0, angle_sum = 0;
  int n = 0;
  for (double phi = -45; phi <= 45; phi += 2)
    for (double y = -12; y <= 12; y += 3) {
      const double a = phi * M_PI / 180;
      double d, angle;
      ModelError(m, Eigen::Vector3d(R * std::sin(a), y, R * (1 - std::cos(a))),
                 Eigen::Vector3d(-std::sin(a), 0, std::cos(a)), &d, &angle);
      sse += d * d, angle_sum += angle, ++n;
    }
  std::cout << "strip: " << s.aperture << " aperture, " << s.basis << " order " << s.residual_order
            << ", distance rms " << std::sqrt(sse / n) << " mm, normal mean " << angle_sum / n << " deg, tilt "
            << s.frame_tilt_deg << " deg\n";
  EXPECT_LE(std::sqrt(sse / n), 0.05);
  EXPECT_LE(angle_sum / n, 0.05);
}

TEST(ScanFit, OverhangInEveryFrameWarnsAndFitsTheSingleValuedPart) {
  // A breaking wave, x = t + 25 sin(2 pi t / 100), z = 30 cos(2 pi t / 100),
  // 200 mm long: its tangent turns through every direction of the xz plane, so
  // no fit axis makes it single-valued.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> G(0, 0.05);
  Points P(80000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double t = 150 * U(rng), y = 100 * U(rng), a = 2 * M_PI * t / 100;
    P.row(i) << t + 25 * std::sin(a) + G(rng), y + G(rng), 30 * std::cos(a) + G(rng);
  }
  FitSummary s;
  FitSurface(P, FitOptions{}, &s);
  for (const auto& w : s.warnings) std::cout << "warning: " << w << "\n";
  std::cout << "overhang: folded " << s.folded_fraction << ", points left out " << s.points_folded << " of "
            << P.rows() << "\n";
  EXPECT_FALSE(s.height_field);
  EXPECT_GT(s.folded_fraction, 0.02);
  EXPECT_GT(s.points_folded, 1000);
  bool warned = false;
  for (const auto& w : s.warnings) warned = warned || w.find("not a height field in any fit frame") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace anamorph::scan
