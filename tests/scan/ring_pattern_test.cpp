// The coarse rotation about the ring axis from the pattern of bolts on the
// clamp ring, and the rim of a sector of the mirror: what a partial scan sees.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/register.h"
#include "circle_fit.h"
#include "error_message.h"

namespace anamorph::scan {
namespace {

using test_support::MessageOf;

constexpr double kDeg = M_PI / 180;

// Fixture-frame points of a view of the azimuths [from, from + span): ring
// top (r 150-190 mm, z 0) with bolt heads 8 mm high and 6 mm in radius at
// r 170 mm, and the bench (r 190-300 mm, z -40), about one point per mm^2,
// 0.1 mm noise; returned in a frame turned by -frame_angle about Z.
Points RingView(double from, double span, double frame_angle, const std::vector<double>& bolts_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> noise(0, 0.1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 200000; ++i) {
    const double r = std::sqrt(150.0 * 150 + U(rng) * (300.0 * 300 - 150.0 * 150));
    const double a = from + span * U(rng);
    const double x = r * std::cos(a), y = r * std::sin(a);
    double z = r < 190 ? 0.0 : -40.0;
    for (double b : bolts_deg)
      if (std::hypot(x - 170 * std::cos(b * kDeg), y - 170 * std::sin(b * kDeg)) < 6) z = 8;
    const double c = std::cos(-frame_angle), s = std::sin(-frame_angle);
    pts.emplace_back(c * x - s * y, s * x + c * y, z + noise(rng));
  }
  Points P(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) P.row(i) = pts[i].transpose();
  return P;
}

TEST(ScanRingPattern, IrregularBoltsFixTheRotationOfTwoSectors) {
  const std::vector<double> bolts = {10, 47, 95, 128, 170, 200, 260, 301};
  for (double truth_deg : {-143.0, 37.5, 171.2}) {
    // Sectors of 160 deg overlapping by 120 deg: three bolts in common.
    const Points ref = RingView(0, 160 * kDeg, 0, bolts, 1);
    const Points mov = RingView(40 * kDeg, 160 * kDeg, truth_deg * kDeg, bolts, 2);
    double contrast = 0;
    int matched = 0;
    const double angle = SearchRingPattern(ref, mov, 150, 1.0, RegistrationOptions{}, &contrast, &matched);
    EXPECT_NEAR(std::remainder(angle / kDeg - truth_deg, 360), 0, 0.3) << truth_deg;
    EXPECT_GE(contrast, RegistrationOptions{}.min_pattern_contrast) << truth_deg;
    EXPECT_GE(matched, 10) << truth_deg;
  }
}

TEST(ScanRingPattern, ARingWithoutBoltsIsRefused) {
  const Points ref = RingView(0, 160 * kDeg, 0, {}, 1);
  const Points mov = RingView(100 * kDeg, 160 * kDeg, 1.0, {}, 2);
  const std::string msg = MessageOf([&] { SearchRingPattern(ref, mov, 150, 1.0, RegistrationOptions{}, nullptr, nullptr); });
  EXPECT_NE(msg.find("share no region"), std::string::npos) << msg;
}

TEST(ScanRingPattern, BoltsMovedBetweenTheScansLeaveTheRotationOpen) {
  // The same sectors, but the bolts moved between the scans: no rotation
  // makes the patterns agree, and a match of one bolt with another scores
  // no better than the next one (the caller refuses a contrast this low).
  const Points ref = RingView(0, 160 * kDeg, 0, {10, 47, 95, 128}, 1);
  const Points mov = RingView(0, 160 * kDeg, 0.5, {20, 80, 110, 150}, 2);
  double contrast = 0;
  const std::string msg =
      MessageOf([&] { SearchRingPattern(ref, mov, 150, 1.0, RegistrationOptions{}, &contrast, nullptr); });
  if (msg.empty()) {
    EXPECT_LT(contrast, RegistrationOptions{}.min_coarse_contrast);
  }
}

// Points of a sector of a disc of radius 200 about (30, -20), the sector's
// apex at the centre, with its outermost band as the edge.
void Sector(double span, std::vector<Eigen::Vector2d>* footprint, std::vector<Eigen::Vector2d>* edge) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const double r = 200 * std::sqrt(U(rng)), a = span * U(rng);
    footprint->emplace_back(30 + r * std::cos(a), -20 + r * std::sin(a));
  }
  for (int i = 0; i < 60; ++i) {  // the arc, and the two straight cut edges
    const double a = span * i / 59.0, r = 200 * i / 59.0;
    edge->emplace_back(30 + 199 * std::cos(a), -20 + 199 * std::sin(a));
    edge->emplace_back(30 + r, -20.0);
    edge->emplace_back(30 + r * std::cos(span), -20 + r * std::sin(span));
  }
}

TEST(ScanRingPattern, TheRimOfASectorIsItsArcNotItsCutEdges) {
  for (double span_deg : {80.0, 160.0, 250.0}) {
    std::vector<Eigen::Vector2d> footprint, edge;
    Sector(span_deg * kDeg, &footprint, &edge);
    Eigen::Vector2d c;
    double r = 0;
    ASSERT_TRUE(internal::BoundaryCircle(edge, footprint, 2.0, &c, &r)) << span_deg;
    EXPECT_NEAR(r, 199, 1.0) << span_deg;
    EXPECT_NEAR((c - Eigen::Vector2d(30, -20)).norm(), 0, 1.0) << span_deg;
  }
}

}  // namespace
}  // namespace anamorph::scan
