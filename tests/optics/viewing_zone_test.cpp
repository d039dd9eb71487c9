// The viewing zone of `sculpt`: the verification render from a grid of eyes
// around the design eye (issue 15). Small renders keep it quick.
#include "anamorph/optics/viewing_zone.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "anamorph/mesh/image_file.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/viewing_zone_png.h"
#include "error_message.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

using test_support::ExampleInstallation;
using test_support::MessageOf;

// A plane mirror (4 m wide, in y = 0, facing -y) and a torus knot meant to
// be seen 250 mm behind it; the eye looks at the mirror obliquely, so the
// knot's mirror twin in front of the mirror stays out of every zone frame.
constexpr const char* kPlaneMirror = R"({
  "viewer": { "eye": [-1000, -300, 30], "look_at": [40, 250, 30], "fov_deg": 16 },
  "sculpture": { "shape": { "type": "torus_knot", "radius": 60, "tube_radius": 18, "segments": 300, "sides": 24 },
                 "transform": { "translate": [40, 250, 30] } },
  "optics": [ { "name": "wall", "material": "mirror", "shape": { "type": "plane", "width": 4000, "length": 1000 },
                "transform": { "rotate_deg": [90, 0, 0] } } ],
  "deformation": { "delta": "auto", "mu": 1.0 },
  "render": { "width": 64, "height": 64 }
})";

SculptOptions Quiet() { return {.quiet = true}; }

TEST(ViewingZone, CentrePointIsTheDesignEyeVerificationExactly) {
  Installation inst = LoadInstallation(ExampleInstallation("sphere-mirror"));
  inst.viewer.width = inst.viewer.height = 96;  // at most 128: the zone renders at the verification size
  const SculptResult r = ComputeSculpt(inst, Quiet());
  ASSERT_TRUE(r.zone);
  EXPECT_EQ(r.zone->width, 96);
  EXPECT_EQ(r.zone->points.size(), 75u);
  const ZonePoint& c = r.zone->Centre();
  EXPECT_EQ(c.offset_mm, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.eye, inst.viewer.eye);
  EXPECT_EQ(c.agreement, r.stats.agreement);
  EXPECT_EQ(c.error_px_median, r.stats.error_px_median);
  EXPECT_EQ(c.error_px_p95, r.stats.error_px_p95);
  EXPECT_EQ(c.error_px_max, r.stats.error_px_max);
  EXPECT_EQ(c.both_pixels, r.stats.both_pixels);
}

TEST(ViewingZone, EyesMoveInTheViewersFrameWithTheSameViewDirection) {
  CameraSpec design;
  design.eye = {0, -1000, 200};
  design.look_at = {0, 0, 200};  // level: right = +x, up = +z, forward = +y
  const ViewingZoneGrid grid;
  const std::vector<CameraSpec> eyes = ZoneCameras(grid, design);
  ASSERT_EQ(eyes.size(), 75u);
  EXPECT_TRUE(eyes[0].eye.isApprox(Eigen::Vector3d(-150, -1300, 100)));  // left, down, back
  EXPECT_TRUE(eyes[74].eye.isApprox(Eigen::Vector3d(150, -700, 300)));   // right, up, forward
  for (const CameraSpec& e : eyes) EXPECT_TRUE((e.look_at - e.eye).isApprox(design.look_at - design.eye));
}

TEST(ViewingZone, PlaneMirrorIsRightFromEveryEye) {
  // An exact mirror image is right from everywhere: the whole grid is the sweet spot.
  const SculptResult r = ComputeSculpt(ParseInstallation(kPlaneMirror, "plane.json"), Quiet());
  ASSERT_TRUE(r.zone);
  for (const ZonePoint& p : r.zone->points) {
    EXPECT_GT(p.both_pixels, 0) << p.offset_mm.transpose();
    EXPECT_GT(p.agreement, 0.99) << p.offset_mm.transpose();
    EXPECT_LT(p.error_px_median, 0.01) << p.offset_mm.transpose();
    EXPECT_TRUE(p.Right());
  }
  EXPECT_EQ(r.zone->region.points, 75);
  const SweetSpot& s = r.zone->sweet_spot;
  EXPECT_EQ(s.points, s.of);
  EXPECT_EQ(s.of, 15);
  EXPECT_NEAR(s.width_mm, 300, 1e-9);  // the camera's right is level: the full span on the floor
  EXPECT_NEAR(s.depth_mm, 600, 1e-9);
  // Centred on the design eye (the grid is symmetric), on the lowest point of the mirror.
  EXPECT_NEAR(s.centre_floor.x(), -1000, 1e-9);
  EXPECT_NEAR(s.centre_floor.y(), -300, 1e-9);
  EXPECT_NEAR(s.centre_floor.z(), -500, 1e-6);
  EXPECT_FALSE(s.floor_given);
}

TEST(ViewingZone, SphereMirrorErrorGrowsAwayFromTheDesignEye) {
  Installation inst = LoadInstallation(ExampleInstallation("sphere-mirror"));
  inst.viewer.width = inst.viewer.height = 128;
  const SculptResult r = ComputeSculpt(inst, Quiet());
  ASSERT_TRUE(r.zone);
  const ViewingZone& z = *r.zone;
  // The sculpture is deformed for one eye: the sweet spot is smaller than the grid.
  EXPECT_TRUE(z.Centre().Right());
  EXPECT_GE(z.sweet_spot.points, 1);
  EXPECT_LT(z.sweet_spot.points, z.sweet_spot.of);
  EXPECT_LT(z.region.points, 75);
  EXPECT_LT(z.sweet_spot.width_mm, 300);
  // 150 mm right at the eye height reads worse than 75 mm right, which reads worse than the design eye.
  EXPECT_GT(z.At(3, 2, 1).error_px_median, z.Centre().error_px_median);
  EXPECT_GT(z.At(4, 2, 1).error_px_median, z.At(3, 2, 1).error_px_median);

  inst.viewing_zone.grid = {{100, 0, 0}, {3, 1, 1}};  // 100 mm left and right only
  const SculptResult right = ComputeSculpt(inst, Quiet());
  ASSERT_EQ(right.zone->points.size(), 3u);
  EXPECT_EQ(right.zone->At(2, 0, 0).offset_mm, Eigen::Vector3d(100, 0, 0));
  EXPECT_GT(right.zone->At(2, 0, 0).error_px_median, right.zone->Centre().error_px_median + 1.0);
}

TEST(ViewingZone, FloorGivenInTheInstallationPlacesTheSweetSpot) {
  Installation inst = ParseInstallation(kPlaneMirror, "plane.json");
  inst.viewing_zone.floor_z_mm = -800;
  inst.viewing_zone.grid = {{150, 0, 0}, {3, 1, 1}};
  const SculptResult r = ComputeSculpt(inst, Quiet());
  EXPECT_TRUE(r.zone->sweet_spot.floor_given);
  EXPECT_EQ(r.zone->sweet_spot.centre_floor.z(), -800);
  EXPECT_NEAR(r.zone->sweet_spot.depth_mm, 0, 1e-12);  // one point deep
}

TEST(ViewingZone, OffMeansNoZoneAndTheSummarySaysSo) {
  Installation inst = ParseInstallation(kPlaneMirror, "plane.json");
  inst.viewing_zone.enabled = false;
  const SculptResult r = ComputeSculpt(inst, Quiet());
  EXPECT_FALSE(r.zone);
  const fs::path out = test_support::EmptyOutputDir("viewing_zone", "off");
  const nlohmann::json j = nlohmann::json::parse(WriteSculptOutputs(r, out).json);
  EXPECT_EQ(j["viewing_zone"], nlohmann::json({{"enabled", false}}));
  EXPECT_FALSE(fs::exists(out / "viewing_zone.png"));
  fs::remove_all(out);
}

TEST(ViewingZone, SummaryAndHeatMap) {
  const fs::path out = test_support::EmptyOutputDir("viewing_zone", "summary");
  const nlohmann::json j =
      nlohmann::json::parse(WriteSculptOutputs(ComputeSculpt(ParseInstallation(kPlaneMirror, "plane.json"), Quiet()), out).json);
  const nlohmann::json& z = j["viewing_zone"];
  EXPECT_EQ(z["axes_mm"]["horizontal"], nlohmann::json({-150.0, -75.0, 0.0, 75.0, 150.0}));
  EXPECT_EQ(z["axes_mm"]["vertical"], nlohmann::json({-100.0, -50.0, 0.0, 50.0, 100.0}));
  EXPECT_EQ(z["axes_mm"]["depth"], nlohmann::json({-300.0, 0.0, 300.0}));
  ASSERT_EQ(z["points"].size(), 75u);
  EXPECT_EQ(z["points"][37]["offset_mm"], nlohmann::json({0.0, 0.0, 0.0}));  // the centre
  EXPECT_EQ(z["points"][37]["error_px_median"], j["verification"]["error_px_median"]);
  EXPECT_EQ(z["region"]["points"], 75);
  EXPECT_EQ(z["sweet_spot"]["size_mm"].size(), 2u);
  EXPECT_EQ(z["image"], "viewing_zone.png");
  // One panel per depth slice: 3 x 5 cells of 44 px, 24 px apart, 16 px margins;
  // title, panel labels and the legend above and below the 5 rows.
  EXPECT_EQ(ViewingZonePngSize({5, 5, 3}), Eigen::Vector2i(740, 366));
  const cv::Mat png = ReadColourImage(out / "viewing_zone.png");
  EXPECT_EQ(png.cols, 740);
  EXPECT_EQ(png.rows, 366);
  fs::remove_all(out);
}

TEST(ViewingZone, ZoneRendersAtMost128PixelsOnItsLongerSideByDefault) {
  ViewingZoneOptions z;
  EXPECT_EQ(z.RenderSize(512, 512), Eigen::Vector2i(128, 128));
  EXPECT_EQ(z.RenderSize(1024, 512), Eigen::Vector2i(128, 64));
  EXPECT_EQ(z.RenderSize(100, 64), Eigen::Vector2i(100, 64));
  z.width = 40;
  z.height = 30;
  EXPECT_EQ(z.RenderSize(512, 512), Eigen::Vector2i(40, 30));
}

TEST(ViewingZone, CheckNamesTheFieldItsValueAndTheRule) {
  const auto check = [](ViewingZoneOptions z) { return MessageOf([&] { z.Check("f.json.viewing_zone"); }); };
  ViewingZoneOptions z;
  EXPECT_EQ(check(z), "");
  z.grid.points = {4, 5, 3};
  EXPECT_EQ(check(z), "f.json.viewing_zone.points = [4, 5, 3]: the horizontal count must be odd and in 1..31, so the "
                      "design eye is the centre point");
  z = {};
  z.grid.half_extent_mm = {150, -1, 300};
  EXPECT_EQ(check(z), "f.json.viewing_zone.half_extent_mm = [150, -1, 300]: the vertical half extent must be in "
                      "[0, 10000] mm (0 keeps the eye on that axis)");
  z = {};
  z.width = 64;
  EXPECT_NE(check(z).find("f.json.viewing_zone.width x height = 64 x 0: give both or neither"), std::string::npos);
  z.height = 4;
  EXPECT_NE(check(z).find("f.json.viewing_zone.height = 4: must be in 8..16384"), std::string::npos);
}

}  // namespace
}  // namespace anamorph::optics
