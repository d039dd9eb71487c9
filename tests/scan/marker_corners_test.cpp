// FindMarkers on single markers rendered under random perspective: the
// corners of the midline square against their true projections, with the
// sRGB and the linear tone curve (the bias that moved issue 20's scale).
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/marker_corners.h"

namespace anamorph::scan {
namespace {

struct RenderedMarker {
  cv::Mat image;                          // 8-bit grey
  std::array<Eigen::Vector2d, 4> truth;   // midline-square corners, COLMAP pixel convention
};

double SrgbOf(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

// Marker `id` of 4X4_50 (6 cells), `side_px` across, turned and tilted at
// random, on a white page with a margin of 1.2-1.8 cells; 4 x 4 samples a
// pixel in linear light, then Gaussian blur, the tone curve, noise, 8 bits.
RenderedMarker RenderMarker(int id, double side_px, bool srgb, std::mt19937* rng, double squash = 1) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(*rng); };
  const int size = static_cast<int>(std::ceil(2.4 * side_px)) + 20;
  cv::Mat bits;
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50), id, 6, bits, 1);
  // Marker plane (0..1 across) to image: a square turned by a random angle
  // whose corners are moved by up to 12 % of the side (perspective).
  const double a = uni(0, 2 * M_PI);
  const Eigen::Vector2d c(size / 2.0 + uni(-2, 2), size / 2.0 + uni(-2, 2));
  std::vector<cv::Point2f> from = {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, to;
  for (const auto& q : from) {
    const Eigen::Vector2d l = side_px * Eigen::Vector2d(q.x - 0.5, squash * (q.y - 0.5));
    const Eigen::Vector2d p = c + Eigen::Rotation2Dd(a) * l + side_px * Eigen::Vector2d(uni(-0.06, 0.06), uni(-0.06, 0.06));
    to.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  const cv::Matx33d H = cv::getPerspectiveTransform(from, to), Hi = H.inv();
  const double margin = uni(1.2, 1.8) / 6;
  const double white = uni(0.6, 0.9), black = uni(0.02, 0.06), paper = 0.25;
  cv::Mat lin(size, size, CV_64F);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      double sum = 0;
      for (int s = 0; s < 16; ++s) {
        const cv::Vec3d x = Hi * cv::Vec3d(u + (s % 4 + 0.5) / 4, v + (s / 4 + 0.5) / 4, 1);
        const double mx = x[0] / x[2], my = x[1] / x[2];
        double albedo = paper;
        if (mx > -margin && my > -margin && mx < 1 + margin && my < 1 + margin) albedo = white;
        if (mx >= 0 && my >= 0 && mx < 1 && my < 1)
          albedo = bits.at<std::uint8_t>(std::min(5, static_cast<int>(my * 6)), std::min(5, static_cast<int>(mx * 6))) ? white : black;
        sum += albedo;
      }
      lin.at<double>(v, u) = sum / 16;
    }
  cv::GaussianBlur(lin, lin, cv::Size(0, 0), uni(0.3, 0.8));
  const double noise = uni(0.3, 1.5);
  RenderedMarker out;
  out.image.create(size, size, CV_8U);
  std::normal_distribution<double> n(0, noise);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      const double l = lin.at<double>(v, u);
      out.image.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(255 * (srgb ? SrgbOf(l) : l) + n(*rng));
    }
  // The midline square: half a cell inside the outer edge, in the marker plane.
  const double inset = 0.5 / 6;
  const double q[4][2] = {{inset, inset}, {1 - inset, inset}, {1 - inset, 1 - inset}, {inset, 1 - inset}};
  for (int j = 0; j < 4; ++j) {
    const cv::Vec3d x = H * cv::Vec3d(q[j][0], q[j][1], 1);
    out.truth[j] = Eigen::Vector2d(x[0] / x[2], x[1] / x[2]);
  }
  return out;
}

struct CornerBias {
  double outward_px = 0;  // mean corner error along the outward diagonal (+: the square too large)
  double rms_px = 0;
  int found = 0, tried = 0;
};

CornerBias MeasureBias(bool srgb, double min_px, double max_px, double squash, unsigned seed) {
  std::mt19937 rng(seed);
  CornerBias b;
  double sse = 0;
  int corners = 0;
  std::vector<int> ids;
  for (int id = 0; id < 50; ++id)
    if (MarkerMeasurable("4X4_50", id)) ids.push_back(id);
  EXPECT_EQ(ids.size(), 36u);
  for (int k = 0; k < 40; ++k) {
    const int id = ids[static_cast<std::size_t>(k) % ids.size()];
    const RenderedMarker m = RenderMarker(id, std::uniform_real_distribution<double>(min_px, max_px)(rng), srgb, &rng, squash);
    ++b.tried;
    const MarkerImage found = FindMarkers(m.image, "4X4_50");
    EXPECT_NEAR(found.side_fraction, 5.0 / 6, 1e-12);
    for (const MarkerSighting& s : found.markers) {
      if (s.id != id) continue;
      ++b.found;
      const Eigen::Vector2d centre = (m.truth[0] + m.truth[1] + m.truth[2] + m.truth[3]) / 4;
      for (int j = 0; j < 4; ++j) {
        const Eigen::Vector2d e = s.corners[j] - m.truth[j];
        b.outward_px += e.dot((m.truth[j] - centre).normalized());
        sse += e.squaredNorm();
        ++corners;
      }
    }
  }
  b.outward_px /= std::max(1, corners);
  b.rms_px = std::sqrt(sse / std::max(1, corners));
  return b;
}

TEST(MarkerCorners, SubPixelCornersAreUnbiasedWithEitherToneCurve) {
  // Seen square on, and at about 37 deg elevation (cells 0.6 times as deep as wide).
  for (double squash : {1.0, 0.6})
  for (bool srgb : {true, false}) {
    const CornerBias b = MeasureBias(srgb, 28, 60, squash, srgb ? 71 : 72);
    std::cout << (srgb ? "sRGB" : "linear") << ", squash " << squash << ": " << b.found << " of " << b.tried
              << " markers, outward bias " << b.outward_px << " px, corner rms " << b.rms_px << " px\n";
    EXPECT_GE(b.found, b.tried * (squash < 1 ? 7 : 9) / 10);
    EXPECT_LT(std::abs(b.outward_px), 0.05);
    EXPECT_LT(b.rms_px, squash < 1 ? 0.8 : 0.35);  // random: noise, blur and the 8 bits; averaged over views and markers
  }
}

TEST(MarkerCorners, SmallMarkersHaveASmallBias) {
  // 20-28 px markers: cells of 3.3-4.7 px, the profiles barely a cell wide;
  // measured 0.04 px outwards (docs/scan.md): a known limit, bounded here.
  for (bool srgb : {true, false}) {
    const CornerBias b = MeasureBias(srgb, 20, 28, 1.0, srgb ? 81 : 82);
    std::cout << (srgb ? "sRGB" : "linear") << " small: " << b.found << " of " << b.tried << " markers, outward bias "
              << b.outward_px << " px, corner rms " << b.rms_px << " px\n";
    EXPECT_GE(b.found, b.tried * 7 / 10);
    EXPECT_LT(std::abs(b.outward_px), 0.08);
  }
}

TEST(MarkerCorners, MarkerWithAnAllBlackSideIsRejectedNotMismeasured) {
  // Id 1 of 4X4_50 has no white bit along its first side: no midline there.
  EXPECT_FALSE(MarkerMeasurable("4X4_50", 1));
  EXPECT_TRUE(MarkerMeasurable("4X4_50", 0));
  std::mt19937 rng(91);
  const RenderedMarker m = RenderMarker(1, 40, true, &rng);
  const MarkerImage found = FindMarkers(m.image, "4X4_50");
  EXPECT_TRUE(found.markers.empty());
  EXPECT_EQ(found.rejected, 1);
}

TEST(MarkerCorners, UnknownDictionaryNamesTheOption) {
  try {
    MarkerCells("7X7_1000");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("photos.dictionary"), std::string::npos) << e.what();
  }
  EXPECT_EQ(MarkerCells("4X4_50"), 6);
  EXPECT_EQ(MarkerCells("6X6_250"), 8);
}

}  // namespace
}  // namespace anamorph::scan
