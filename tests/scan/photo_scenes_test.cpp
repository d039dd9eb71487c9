// Rendered photo sets (photo_scene.h) drawn at random per seed: the marker
// corners against the true projections, and whole scans through COLMAP.
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/marker_corners.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"
#include "photo_scene.h"
#include "test_support.h"

namespace anamorph::scan {
namespace {
namespace fs = std::filesystem;

Eigen::Vector2d Project(const test::PhotoScene& s, const Eigen::Isometry3d& T, const Eigen::Vector3d& X) {
  const Eigen::Vector3d x = T * X;
  return Eigen::Vector2d(s.focal_px * x.x() / x.z() + s.width / 2.0, s.focal_px * x.y() / x.z() + s.height / 2.0);
}

struct CornerStats {
  double side_error = 0;  // mean relative side error
  double corner_rms_px = 0;
  int markers = 0;
};

// Refined corners (or, with aruco_only, OpenCV's sub-pixel corners) against the truth.
CornerStats MeasureCorners(const test::PhotoScene& s, const fs::path& dir, bool aruco_only, double min_squareness) {
  const test::RenderedPhotos truth = test::RenderPhotoScene(s, dir);
  CornerStats st;
  double sse = 0;
  int corners = 0;
  for (std::size_t v = 0; v < truth.names.size(); ++v) {
    const cv::Mat img = cv::imread((dir / truth.names[v]).string(), cv::IMREAD_GRAYSCALE);
    std::vector<MarkerSighting> found;
    if (aruco_only) {
      std::vector<std::vector<cv::Point2f>> c;
      std::vector<int> ids;
      const auto params = cv::aruco::DetectorParameters::create();
      params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
      cv::aruco::detectMarkers(img, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50), c, ids, params);
      for (std::size_t k = 0; k < ids.size(); ++k) {
        MarkerSighting m;
        m.id = ids[k];
        // Their corners moved to the midline square, as FindMarkers reports.
        Eigen::Vector2d centre = Eigen::Vector2d::Zero();
        for (int j = 0; j < 4; ++j) m.corners[j] = Eigen::Vector2d(c[k][j].x + 0.5, c[k][j].y + 0.5), centre += m.corners[j] / 4;
        for (auto& q : m.corners) q += (centre - q) / 6;
        found.push_back(m);
      }
    } else {
      found = FindMarkers(img, "4X4_50").markers;
    }
    for (const MarkerSighting& m : found) {
      if (Squareness(m) < min_squareness) continue;
      const auto it = std::find(truth.marker_ids.begin(), truth.marker_ids.end(), m.id);
      if (it == truth.marker_ids.end()) continue;
      std::array<Eigen::Vector2d, 4> t;
      const auto& X = truth.marker_corners[static_cast<std::size_t>(it - truth.marker_ids.begin())];
      const Eigen::Vector3d centre = (X[0] + X[1] + X[2] + X[3]) / 4;
      for (int j = 0; j < 4; ++j) t[j] = Project(s, truth.camera_from_world[v], X[j] + (centre - X[j]) / 6);
      double e = 0;
      for (int j = 0; j < 4; ++j) {
        e += ((m.corners[j] - m.corners[(j + 1) % 4]).norm() / (t[j] - t[(j + 1) % 4]).norm() - 1) / 4;
        sse += (m.corners[j] - t[j]).squaredNorm();
        ++corners;
      }
      st.side_error += e * 4;
      ++st.markers;
    }
  }
  st.side_error /= std::max(1, corners);
  st.corner_rms_px = std::sqrt(sse / std::max(1, corners));
  return st;
}

TEST(ScanPhotos, MarkerCornersAreUnbiasedWhateverTheToneCurve) {
  // Three views of each scene, the sightings ScaleFromSightings prefers
  // (squareness >= 0.75). ArUco's own corners read 1-2 % small in sRGB and
  // large in linear images; the midlines measured -0.36 to +0.12 % here.
  double sum = 0;
  int scenes = 0;
  for (unsigned seed : {301u, 302u, 303u, 304u}) {
    for (bool srgb : {true, false}) {
      test::PhotoScene s = test::RandomPhotoScene(seed, 3, 1024);
      s.srgb = srgb;
      const fs::path dir = fs::path(ANAMORPH_BINARY_DIR) / "test_out" / "scan" / "photo_corners";
      fs::remove_all(dir);
      const CornerStats ours = MeasureCorners(s, dir, false, 0.75), aruco = MeasureCorners(s, dir, true, 0.75);
      std::cout << test::Describe(s) << "\n  refined: " << ours.markers << " markers, side " << 100 * ours.side_error
                << " %, corner rms " << ours.corner_rms_px << " px; aruco: " << aruco.markers << " markers, side "
                << 100 * aruco.side_error << " %, rms " << aruco.corner_rms_px << " px\n";
      EXPECT_GE(ours.markers, aruco.markers * 6 / 10);
      EXPECT_LT(std::abs(ours.side_error), 0.005);
      EXPECT_LT(std::abs(ours.side_error), std::abs(aruco.side_error));
      sum += std::abs(ours.side_error), ++scenes;
    }
  }
  EXPECT_LT(sum / scenes, 0.0025);  // mean |side error| over the eight
}

}  // namespace
}  // namespace anamorph::scan

namespace anamorph::scan {
namespace {

// A photo scene scanned end to end (RunPhotoScan with the die diameter known).
struct SceneRun {
  bool refused = false;
  std::string message;
  double radius_mm = 0, mm_per_unit = 0, mm_per_unit_error = 0;
  nlohmann::json summary;
};

SceneRun ScanScene(const test::PhotoScene& s, const fs::path& root, const fs::path& model_dir, PhotoOptions po) {
  po.marker_size_mm = s.marker_mm;
  ScanOptions so;
  so.die_diameter_mm = 2 * s.rim_radius_mm;
  so.fit.max_order = 4;
  SceneRun run;
  try {
    const PhotoScanResult r = RunPhotoScan(root / "images", model_dir, root / "out", po, so);
    run.radius_mm = r.scan.fit.sphere_radius_mm;
    run.mm_per_unit = r.photos.mm_per_unit;
    run.mm_per_unit_error = r.photos.mm_per_unit_error;
    run.summary = test_support::ReadJsonFile(root / "out" / "summary.json");
  } catch (const Error& e) {
    run.refused = true;
    run.message = e.what();
    EXPECT_FALSE(fs::exists(root / "out")) << "a refused scan wrote " << (root / "out").string();
  }
  std::cout << test::Describe(s) << "\n  "
            << (run.refused ? "refused: " + run.message
                            : "R " + Str(run.radius_mm) + " mm (" + Str(100 * (run.radius_mm / s.radius_mm - 1)) +
                                  " %), " + Str(run.mm_per_unit) + " +- " + Str(run.mm_per_unit_error) + " mm/unit")
            << "\n";
  return run;
}

// Rendered, and given the true cameras as a COLMAP model in units of 1/7.3 mm:
// the marker scale and the checks without running COLMAP.
SceneRun TrueCameraScene(const test::PhotoScene& s, const std::string& name, int dome_points = 15000) {
  const fs::path root = test_support::EmptyOutputDir("scan", name);
  const test::RenderedPhotos photos = test::RenderPhotoScene(s, root / "images");
  test::WriteTrueModel(s, photos, root / "model", 1 / 7.3, dome_points);
  return ScanScene(s, root, root / "model", PhotoOptions{});
}

TEST(ScanPhotos, ScaleFromTrueCamerasWithinATenthOfAPercent) {
  // Within 0.1 % or refused naming what is missing; never a wrong mirror.
  int finished = 0;
  for (unsigned seed : {511u, 512u, 513u, 514u}) {
    test::PhotoScene s = test::RandomPhotoScene(seed, 6, 1024);
    s.srgb = seed % 2;
    const SceneRun run = TrueCameraScene(s, "photo_true_cameras");
    if (run.refused) {
      EXPECT_NE(run.message.find("photos: "), std::string::npos) << run.message;
      continue;
    }
    ++finished;
    EXPECT_NEAR(run.mm_per_unit, 1 / 7.3, 0.001 / 7.3);
    EXPECT_LT(run.mm_per_unit_error, 0.001 / 7.3);
    EXPECT_NEAR(run.radius_mm, s.radius_mm, 0.001 * s.radius_mm);
    const nlohmann::json& ph = run.summary.at("photos");
    EXPECT_NEAR(ph.at("scale").at("mm_per_unit").get<double>(), run.mm_per_unit, 1e-9);
    EXPECT_GE(ph.at("scale").at("markers_used").get<int>(), 3);
    EXPECT_EQ(ph.at("markers").size(), static_cast<std::size_t>(s.markers));
  }
  EXPECT_GE(finished, 2) << "most scenes refused";
}

TEST(ScanPhotos, NoMarkersIsRefusedAndNothingWritten) {
  test::PhotoScene s = test::RandomPhotoScene(521, 4, 1024);
  s.markers = 0;
  const SceneRun run = TrueCameraScene(s, "photo_no_markers");
  ASSERT_TRUE(run.refused);
  EXPECT_NE(run.message.find("0 ArUco marker"), std::string::npos) << run.message;
  EXPECT_NE(run.message.find("--die-diameter"), std::string::npos) << run.message;
}

TEST(ScanPhotos, MirrorWithoutPointsIsRefusedNotReplacedByTheBench) {
  test::PhotoScene s = test::RandomPhotoScene(531, 4, 1024);
  s.bench_drop_mm = 40, s.bench_density = 1;
  const SceneRun run = TrueCameraScene(s, "photo_no_mirror", 0);
  ASSERT_TRUE(run.refused) << "R " << run.radius_mm << " mm written for a dome of " << s.radius_mm << " mm";
  EXPECT_GT(run.message.size(), 40u) << run.message;
}

// Through COLMAP: 8 views of 1024 x 768, seeds the defaults do not use.
void ColmapScene(unsigned seed, bool srgb) {
  test::PhotoScene s = test::RandomPhotoScene(seed, 8, 1024);
  s.srgb = srgb;
  const fs::path root = test_support::EmptyOutputDir("scan", "photo_colmap_" + std::to_string(seed));
  test::RenderPhotoScene(s, root / "images");
  PhotoOptions po;
  po.colmap_executable = ANAMORPH_TEST_COLMAP;
  po.max_features = 2000;
  const SceneRun run = ScanScene(s, root, "", po);
  if (run.refused) {  // a refusal says what is missing (ScanScene checked that nothing was written)
    EXPECT_GT(run.message.size(), 40u) << run.message;
    return;
  }
  EXPECT_NEAR(run.radius_mm, s.radius_mm, 0.001 * s.radius_mm);
  const nlohmann::json& secs = run.summary.at("photos").at("colmap_seconds");
  EXPECT_GT(secs.at("extraction").get<double>(), 0);
  EXPECT_GT(secs.at("mapping").get<double>(), 0);
}

TEST(ScanPhotos, ColmapSceneSrgb) { ColmapScene(601, true); }
TEST(ScanPhotos, ColmapSceneLinear) { ColmapScene(602, false); }

}  // namespace
}  // namespace anamorph::scan
