#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/height_field.h"
#include "anamorph/deflect/patterns.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {
namespace {

TEST(DeflectHeightField, RaysHitTheMeshWhereTheDomeIs) {
  DomeOptions o;
  o.ripple_amplitude_mm = 0.1;
  const HeightField field(MakeDome(o));
  const Eigen::Vector3d camera(-180, 0, 1250);
  double worst = 0;
  for (double x = -400; x <= 400; x += 100)
    for (double y = -400; y <= 400; y += 100) {
      if (x * x + y * y > 480 * 480) continue;
      const Eigen::Vector3d target(x, y, o.Height(x, y));
      const auto hit = field.Intersect(camera, (target - camera).normalized());
      ASSERT_TRUE(hit) << x << " " << y;
      // The mesh is piecewise planar between exact vertices: within the chord sag of a 5 mm cell.
      worst = std::max(worst, std::abs(hit->z() - o.Height(hit->x(), hit->y())));
      const auto at = field.At(hit->x(), hit->y());
      EXPECT_NEAR(at->z, hit->z(), 1e-9);
    }
  EXPECT_LT(worst, 0.01);
  EXPECT_FALSE(field.Intersect(camera, Eigen::Vector3d(0, 0, 1)));
}

TEST(DeflectHeightField, RejectsAMirrorFacingDown) {
  mesh::TriMesh m = MakeDome(DomeOptions{});
  m.F.col(1).swap(m.F.col(2));
  EXPECT_THROW(HeightField{m}, Error);
}

TEST(DeflectPatterns, WritesTheSequenceWithTheDocumentedValues) {
  const auto dir = std::filesystem::temp_directory_path() / ("deflect_patterns_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  Rig rig;  // a 1080p monitor keeps the test quick
  rig.screen.width_px = 1920, rig.screen.height_px = 1080, rig.screen.pitch_mm = 0.2768;
  rig.fringes.periods_px = {2048, 192, 24};
  rig.reference_fringes.periods_px = {2048, 512, 128};
  WritePatterns(dir, rig);
  const auto frames = MeasurementSequence(rig.fringes);
  EXPECT_EQ(frames.size(), 2u + 2 * 3 * 4);
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "measure")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, static_cast<int>(frames.size()));
  pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "reference")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, static_cast<int>(MeasurementSequence(rig.reference_fringes).size() + rig.grey_levels.size()));
  const cv::Mat fine = anamorph::ReadGreyImage(dir / "measure" / "fringe_x_p24_s1.png");
  ASSERT_EQ(fine.cols, 1920);
  ASSERT_EQ(fine.rows, 1080);
  for (int c : {0, 5, 11, 1900}) {
    const double expected = 255 * (0.5 + 0.5 * std::cos(2 * M_PI * (c + 0.5) / 24 - 2 * M_PI / 4));
    EXPECT_NEAR(fine.at<std::uint8_t>(500, c), expected, 0.51) << c;
    EXPECT_EQ(fine.at<std::uint8_t>(0, c), fine.at<std::uint8_t>(1079, c));  // x fringes are constant along y
  }
  const cv::Mat coarse_y = anamorph::ReadGreyImage(dir / "measure" / "fringe_y_p2048_s0.png");
  EXPECT_GT(coarse_y.at<std::uint8_t>(0, 0), coarse_y.at<std::uint8_t>(1079, 0));  // cos falls over the first half period
  std::ifstream order(dir / "measure" / "sequence.txt");
  std::string line;
  std::getline(order, line);
  std::getline(order, line);
  std::getline(order, line);
  EXPECT_EQ(line, "black.png");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::deflect
