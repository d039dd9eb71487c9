// The whole pipeline and the `anamorph fab` contract: files, report keys, bad input.
#include "anamorph/fab/fab.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "anamorph/fab/export.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"
#include "sculptures.h"

#include "test_support.h"

namespace anamorph::fab {
namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Expects RunFab to throw anamorph::Error mentioning `needle`, and `out` not to exist afterwards.
void ExpectBadInput(const std::filesystem::path& input, const FabOptions& options, const std::string& needle,
                    const std::filesystem::path& out) {
  try {
    RunFab(input, out, options);
    FAIL() << "expected an error for " << input;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "partial output left in " << out;
}

TEST(RunFab, DamagedSculptureBecomesACastingWithTheFullReport) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "sculpture");
  const auto input = dir / "sculpture.ply";
  mesh::SaveMesh(input, testing::MakeSculpture({.size_mm = 70.0, .segments = 200, .sides = 20, .hole = true}));
  FabOptions options;
  options.base.height_mm = 1.0;
  const auto out_dir = dir / "out";
  const FabOutput out = RunFab(input, out_dir, options);
  for (const char* name : {"casting.stl", "casting.3mf", "report.json", "report.html", "views.png", "wall_histogram.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out_dir / name)) << name;
  }
  // Nothing but the listed files (no staging folder left behind).
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir)) entries += entry.is_regular_file() ? 1 : 100;
  EXPECT_EQ(entries, 6);
  // The wall chart: blue bars, and the target a red line across the plot.
  const cv::Mat chart = ReadColourImage(out_dir / "wall_histogram.png");
  ASSERT_EQ(chart.cols, 640);
  ASSERT_EQ(chart.rows, 360);
  int bar_pixels = 0, longest_red_column = 0;
  for (int x = 0; x < chart.cols; ++x) {
    int red = 0;
    for (int y = 0; y < chart.rows; ++y) {
      const cv::Vec3b p = chart.at<cv::Vec3b>(y, x);
      bar_pixels += std::abs(p[2] - 60) < 20 && std::abs(p[1] - 120) < 20 && std::abs(p[0] - 180) < 20;
      red += p[2] > 190 && p[1] < 50 && p[0] < 50;
    }
    longest_red_column = std::max(longest_red_column, red);
  }
  EXPECT_GT(bar_pixels, 2000);
  EXPECT_GT(longest_red_column, 200);  // the plot area is about 250 pixels high

  std::ifstream in(out_dir / "report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  for (const char* key : {"closed", "manifold", "self_intersecting", "components"}) EXPECT_TRUE(r["input"].contains(key)) << key;
  for (const char* key : {"closed", "manifold", "self_intersecting", "bounds_volume", "components", "triangles"}) {
    EXPECT_TRUE(r["output"].contains(key)) << key;
  }
  EXPECT_FALSE(r["input"]["closed"].get<bool>());
  EXPECT_TRUE(r["output"]["closed"].get<bool>());
  EXPECT_TRUE(r["output"]["manifold"].get<bool>());
  EXPECT_FALSE(r["output"]["self_intersecting"].get<bool>());
  EXPECT_TRUE(r["output"]["bounds_volume"].get<bool>());
  EXPECT_EQ(r["output"]["components"].get<int>(), 1);  // the drain hole joins outer and cavity
  EXPECT_EQ(r["density_g_cm3"].get<double>(), 8.5);
  EXPECT_EQ(r["shrink_percent"].get<double>(), 2.0);
  EXPECT_EQ(r["wall_mm"]["target"].get<double>(), 4.0);
  EXPECT_GE(r["wall_mm"]["min"].get<double>(), 3.5);
  EXPECT_NEAR(r["wall_mm"]["median"].get<double>(), 4.0, 0.2);
  EXPECT_TRUE(r["repair"]["steps"].is_array());
  EXPECT_FALSE(r["repair"]["steps"].empty());
  EXPECT_TRUE(r["repair"].contains("hausdorff_mm"));
  EXPECT_TRUE(r["warnings"].is_array());
  EXPECT_EQ(r["bbox_mm"]["size"].size(), 3u);
  EXPECT_GE(r["holes"].size(), 1u);

  // Mass is the metal after shrink: volume / 1.02^3 x 8.5 g/cm^3.
  const double volume = r["volume_mm3"].get<double>();
  EXPECT_NEAR(r["mass_g"].get<double>(), volume / std::pow(1.02, 3) * 8.5 / 1000.0, 1e-6 * volume);
  EXPECT_NEAR(r["output"]["triangles"].get<int>(), out.result.casting.NumFaces(), 0);

  // The exported files agree with the report.
  const mesh::TriMesh stl = mesh::LoadMesh(out_dir / "casting.stl");
  const mesh::TriMesh tmf = Read3mf(out_dir / "casting.3mf");
  const int n = r["output"]["triangles"].get<int>();
  EXPECT_EQ(stl.NumFaces(), n);
  EXPECT_EQ(tmf.NumFaces(), n);
  EXPECT_EQ(std::filesystem::file_size(out_dir / "casting.stl"), 84u + 50u * static_cast<unsigned>(n));
  EXPECT_NEAR(mesh::SignedVolume(stl.V, stl.F), volume, 1e-5 * volume);
  EXPECT_NEAR(mesh::SignedVolume(tmf.V, tmf.F), volume, 1e-5 * volume);
}

TEST(RunFab, EmptyFileIsRefusedWithoutOutput) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "empty");
  WriteText(dir / "empty.ply", "");
  ExpectBadInput(dir / "empty.ply", {}, "empty", dir / "out");
}

TEST(RunFab, NanCoordinatesAreRefusedWithoutOutput) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "nan");
  // Binary PLY, so the NaN is a real IEEE value rather than text to parse.
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[12] = {0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, std::numeric_limits<float>::quiet_NaN()};
  bytes.append(reinterpret_cast<const char*>(v), sizeof(v));
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  for (const auto& f : faces) {
    bytes.push_back(3);
    bytes.append(reinterpret_cast<const char*>(f), sizeof(f));
  }
  WriteText(dir / "nan.ply", bytes);
  ExpectBadInput(dir / "nan.ply", {}, "non-finite", dir / "out");
}

TEST(RunFab, PointCloudIsRefusedWithoutOutput) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "cloud");
  WriteText(dir / "cloud.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n");
  ExpectBadInput(dir / "cloud.ply", {}, "point cloud", dir / "out");
}

TEST(RunFab, WallThickerThanThePartIsRefusedWithoutOutput) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "thick");
  mesh::SaveMesh(dir / "ball.ply", mesh::MakeIcosphere(4, 5.0));
  FabOptions options;
  options.hollow_options.wall_mm = 6.0;
  ExpectBadInput(dir / "ball.ply", options, "larger than the part", dir / "out");
}

TEST(RunFab, SolidCastingWithExtraFormats) {
  const auto dir = test_support::EmptyOutputDir("fab_run", "solid");
  mesh::SaveMesh(dir / "ball.ply", mesh::MakeIcosphere(3, 10.0));
  FabOptions options;
  options.hollow = false;
  options.shrink.percent = 0.0;
  options.formats = {"stl", "3mf", "ply", "obj"};
  options.images = false;
  const FabOutput out = RunFab(dir / "ball.ply", dir / "out", options);
  for (const char* name : {"casting.stl", "casting.3mf", "casting.ply", "casting.obj", "report.json", "report.html"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
  const nlohmann::json r = nlohmann::json::parse(out.report_json);
  EXPECT_TRUE(r["wall_mm"]["min"].is_null());
  EXPECT_FALSE(r["repair"]["performed"].get<bool>());
  EXPECT_NEAR(r["volume_mm3"].get<double>(), r["input"]["volume_mm3"].get<double>(), 1e-9);
  EXPECT_NEAR(r["mass_g"].get<double>(), r["volume_mm3"].get<double>() * 8.5e-3, 1e-9);
}

TEST(RunFab, UnknownFormatIsAnError) {
  FabOptions options;
  options.formats = {"step"};
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace anamorph::fab
