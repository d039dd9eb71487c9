// ScaleFromSightings with known cameras: marker corners projected exactly
// (plus noise), a wrong-sized marker and stray sightings rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/marker_scale.h"

namespace anamorph::scan {
namespace {

constexpr double kMmPerUnit = 0.25;  // the model is in units of 4 mm
constexpr double kPrintedSide = 40;         // printed side, mm
constexpr double kFocal = 1200, kWidth = 1600, kHeight = 1200;

struct ScaleScene {
  ColmapModel model;
  std::vector<std::array<Eigen::Vector3d, 4>> midline;  // per marker, model units
};

// `markers` markers on a 300 mm circle (z = 0), seen by 10 cameras from 35-65
// deg elevation; marker `big` (if >= 0) is printed `big_factor` larger.
ScaleScene MakeScene(int markers, int big, double big_factor) {
  ScaleScene s;
  s.model.cameras.push_back({1, "SIMPLE_PINHOLE", static_cast<int>(kWidth), static_cast<int>(kHeight), {kFocal, kWidth / 2, kHeight / 2}});
  for (int k = 0; k < 10; ++k) {
    const double az = 2 * M_PI * k / 10, el = (k % 2 ? 35 : 65) * M_PI / 180, dist = 900;
    const Eigen::Vector3d eye = dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Vector3d fwd = -eye.normalized(), right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized(),
                          down = fwd.cross(right);
    ColmapImage im;
    im.id = k + 1, im.camera_id = 1, im.name = "v" + std::to_string(k);
    im.camera_from_world.linear().row(0) = right.transpose();
    im.camera_from_world.linear().row(1) = down.transpose();
    im.camera_from_world.linear().row(2) = fwd.transpose();
    im.camera_from_world.translation() = -im.camera_from_world.linear() * eye / kMmPerUnit;  // model units
    s.model.images.push_back(im);
  }
  for (int id = 0; id < markers; ++id) {
    const double a = 2 * M_PI * id / markers, side = kPrintedSide * (id == big ? big_factor : 1.0), half = side / 2 * 5 / 6;
    const Eigen::Vector3d c(300 * std::cos(a), 300 * std::sin(a), 0);
    const Eigen::Vector3d u(std::cos(a + 0.3), std::sin(a + 0.3), 0), v(-u.y(), u.x(), 0);
    s.midline.push_back({(c - half * u - half * v) / kMmPerUnit, (c + half * u - half * v) / kMmPerUnit,
                         (c + half * u + half * v) / kMmPerUnit, (c - half * u + half * v) / kMmPerUnit});
  }
  return s;
}

std::vector<MarkerImage> Sightings(const ScaleScene& s, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise_px);
  std::vector<MarkerImage> out;
  for (const ColmapImage& im : s.model.images) {
    MarkerImage mi;
    mi.side_fraction = 5.0 / 6;
    for (std::size_t id = 0; id < s.midline.size(); ++id) {
      MarkerSighting m;
      m.id = static_cast<int>(id);
      bool visible = true;
      for (int j = 0; j < 4; ++j) {
        const Eigen::Vector3d x = im.camera_from_world * s.midline[id][j];
        m.corners[j] = Eigen::Vector2d(kFocal * x.x() / x.z() + kWidth / 2 + n(rng), kFocal * x.y() / x.z() + kHeight / 2 + n(rng));
        visible = visible && x.z() > 0 && m.corners[j].x() > 0 && m.corners[j].x() < kWidth && m.corners[j].y() > 0 &&
                  m.corners[j].y() < kHeight;
      }
      if (visible) mi.markers.push_back(m);
    }
    out.push_back(mi);
  }
  return out;
}

TEST(MarkerScale, KnownCamerasGiveTheScaleWithItsError) {
  const ScaleScene s = MakeScene(8, -1, 1);
  PhotoOptions o;
  o.marker_size_mm = kPrintedSide;
  const MarkerScale ms = ScaleFromSightings(s.model, Sightings(s, 0.1, 3), o, "test");
  EXPECT_EQ(ms.used, 8);
  // Within three of its standard errors, and those a few parts in 10^4 at
  // 0.1 px noise on 44 px midline squares.
  EXPECT_GT(ms.mm_per_unit_error, 0);
  EXPECT_LT(ms.mm_per_unit_error, 5e-4 * kMmPerUnit);
  EXPECT_NEAR(ms.mm_per_unit, kMmPerUnit, 3 * ms.mm_per_unit_error);
  // The error is the spread of the markers over their root count.
  EXPECT_NEAR(ms.mm_per_unit_error / ms.mm_per_unit, ms.side_spread / std::sqrt(8.0), 1e-12);
  ASSERT_EQ(ms.markers.size(), 8u);
  for (const PhotoMarker& m : ms.markers) {
    EXPECT_TRUE(m.used);
    EXPECT_EQ(m.views, 10);
    EXPECT_NEAR(m.side_mm, kPrintedSide, 0.1);
    EXPECT_LT(m.reprojection_px, 0.3);
  }
}

TEST(MarkerScale, WrongSizedMarkerAndStraySightingsAreRejected) {
  const ScaleScene s = MakeScene(7, 4, 1.02);  // marker 4 printed 2 % too large
  std::vector<MarkerImage> found = Sightings(s, 0.1, 4);
  // A stray sighting: marker 1's corner 2 in image 3 is 12 px off.
  for (MarkerSighting& m : found[3].markers)
    if (m.id == 1) m.corners[2] += Eigen::Vector2d(12, -5);
  // A false detection (id 9) in one image only: not triangulated.
  MarkerSighting stray;
  stray.id = 9;
  stray.corners = {Eigen::Vector2d(10, 10), Eigen::Vector2d(40, 10), Eigen::Vector2d(40, 40), Eigen::Vector2d(10, 40)};
  found[0].markers.push_back(stray);
  PhotoOptions o;
  o.marker_size_mm = kPrintedSide;
  const MarkerScale ms = ScaleFromSightings(s.model, found, o, "test");
  EXPECT_EQ(ms.used, 6);
  EXPECT_NEAR(ms.mm_per_unit, kMmPerUnit, 3 * ms.mm_per_unit_error);
  for (const PhotoMarker& m : ms.markers) {
    EXPECT_NE(m.id, 9);
    EXPECT_EQ(m.used, m.id != 4) << "marker " << m.id;
    if (m.id == 4) {
      EXPECT_NEAR(m.side_residual, 0.02, 0.002);
    }
    if (m.id == 1) {
      EXPECT_LT(m.reprojection_px, 0.3);  // the 12 px sighting was dropped
    }
  }
}

TEST(MarkerScale, TooFewMarkersAreRefusedSayingWhatToDo) {
  const ScaleScene s = MakeScene(2, -1, 1);
  PhotoOptions o;
  o.marker_size_mm = kPrintedSide;
  try {
    ScaleFromSightings(s.model, Sightings(s, 0.1, 5), o, "'shots'");
    FAIL() << "two markers were accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 ArUco marker(s)"), std::string::npos) << m;
    EXPECT_NE(m.find("at least 3"), std::string::npos) << m;
    EXPECT_NE(m.find("--die-diameter"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace anamorph::scan
