// `anamorph scan photos PIECE`: the photos of PIECE/photos/ (rendered, with a
// COLMAP model of the true cameras standing in for COLMAP) to PIECE/scan/,
// the die diameter of press.json checked against the rim, the scale in the
// step record and the piece report.
#include <gtest/gtest.h>

#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/piece/report.h"
#include "anamorph/piece/scan_step.h"
#include "photo_scene.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

// A 1000 mm dome (the default die) with 80 mm markers, 6 views of 1024 x 768.
scan::test::PhotoScene PieceScene() {
  scan::test::PhotoScene s;
  s.views = 6, s.width = 1024, s.height = 768, s.focal_px = 1024;
  s.marker_mm = 80, s.ring_width_mm = 200, s.markers = 8, s.seed = 551;
  return s;
}

PieceLayout PieceWithPhotos(const std::string& name, const scan::test::PhotoScene& s) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder(name));
  const scan::test::RenderedPhotos photos = scan::test::RenderPhotoScene(s, piece.photos());
  scan::test::WriteTrueModel(s, photos, piece.root() / "model", 0.2);
  return piece;
}

TEST(PhotoScanStep, PhotosOfAPieceGiveItsMirrorWithTheScale) {
  const scan::test::PhotoScene s = PieceScene();
  const PieceLayout piece = PieceWithPhotos("photo_scan_step", s);
  scan::PhotoOptions po;
  po.marker_size_mm = s.marker_mm;
  scan::ScanOptions so;
  so.fit.max_order = 4;
  const scan::PhotoScanResult r = RunPhotoScanStep(piece, po, so, {}, piece.root() / "model");
  EXPECT_NEAR(r.scan.fit.sphere_radius_mm, s.radius_mm, 0.001 * s.radius_mm);
  EXPECT_NEAR(r.photos.mm_per_unit, 0.2, 0.001 * 0.2);
  ASSERT_TRUE(fs::exists(piece.scan() / "mirror.ply"));
  const nlohmann::json step = test_support::ReadJsonFile(piece.scan() / "step.json");
  EXPECT_EQ(step.at("options").at("die_diameter_mm").get<double>(), 1000);  // the prior from press.json
  EXPECT_NEAR(step.at("results").at("mm_per_unit").get<double>(), r.photos.mm_per_unit, 1e-12);
  const std::string html = PieceReportHtml(piece, PieceReportJson(piece));
  EXPECT_NE(html.find("scale (mm per model unit)"), std::string::npos);
  char expected[64];
  std::snprintf(expected, sizeof expected, "%.6f &plusmn; %.6f", r.photos.mm_per_unit, r.photos.mm_per_unit_error);
  EXPECT_NE(html.find(expected), std::string::npos) << expected;
}

TEST(PhotoScanStep, RimFarFromTheDieOfPressJsonIsRefused) {
  const scan::test::PhotoScene s = PieceScene();
  const PieceLayout piece = PieceWithPhotos("photo_scan_step_die", s);
  nlohmann::json press = test_support::ReadJsonFile(piece.press_config());
  press["die"]["diameter_mm"] = 900.0;  // the photos show a 1000 mm rim
  std::ofstream(piece.press_config()) << press.dump(2);
  scan::PhotoOptions po;
  po.marker_size_mm = s.marker_mm;
  try {
    RunPhotoScanStep(piece, po, scan::ScanOptions{}, {}, piece.root() / "model");
    FAIL() << "a 1000 mm rim was accepted on a 900 mm die";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("from the die diameter 900 mm"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(piece.scan() / "mirror.ply"));
}

}  // namespace
}  // namespace anamorph::piece
