// Import: formats, units, and bad input (clear message, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/simulate.h"
#include "error_message.h"
#include "test_support.h"

namespace anamorph::scan {
namespace {
namespace fs = std::filesystem;

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

using test_support::MessageOf;

TEST(ScanIo, ReadsXyzCsvWithNormalsAndIntensity) {
  const fs::path d = test_support::EmptyOutputDir("scan", "xyz");
  WriteText(d / "a.xyz", "# comment\nx y z\n1 2 3\n4 5 6\n7 8 9.5\n");
  WriteText(d / "b.csv", "1,2,3,0,0,1,0.5\n4,5,6,0,1,0,0.25\n");
  const PointCloud a = LoadScan(d / "a.xyz", ImportOptions{"mm"});
  ASSERT_EQ(a.size(), 3);
  EXPECT_DOUBLE_EQ(a.P(2, 2), 9.5);
  EXPECT_FALSE(a.HasNormals());
  const PointCloud b = LoadScan(d / "b.csv", ImportOptions{"mm"});
  ASSERT_EQ(b.size(), 2);
  ASSERT_TRUE(b.HasNormals());
  ASSERT_TRUE(b.HasIntensity());
  EXPECT_DOUBLE_EQ(b.N(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(b.intensity[1], 0.25);
}

TEST(ScanIo, PlyRoundTripAndMetreGuess) {
  const fs::path d = test_support::EmptyOutputDir("scan", "ply");
  PointCloud c;
  c.P.resize(100, 3);
  for (int i = 0; i < 100; ++i) c.P.row(i) << 0.001 * i, 0.002 * i, 0.5;  // metres
  SaveScan(d / "m.ply", c);
  ImportSummary s;
  const PointCloud back = LoadScan(d / "m.ply", {}, &s);
  ASSERT_EQ(back.size(), 100);
  EXPECT_DOUBLE_EQ(s.scale_to_mm, 1000.0);
  EXPECT_FALSE(s.warning.empty());
  EXPECT_NEAR(back.P(99, 1), 198.0, 1e-3);
  EXPECT_NEAR(back.P(99, 2), 500.0, 1e-3);
  // Meshes (STL) load as their vertices.
  mesh::SaveMesh(d / "s.stl", mesh::MakeIcosphere(2, 100.0));
  EXPECT_EQ(LoadScan(d / "s.stl").size(), 162);
}

TEST(ScanIo, MarkerFiles) {
  const fs::path d = test_support::EmptyOutputDir("scan", "markers");
  WriteText(d / "a.csv", "# exported by the scanner\nid,x,y,z\n7,1.5,2,3\nR12;-4;5.25;6\n");
  const std::vector<Marker> m = LoadMarkers(d / "a.csv", 10.0);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[1].id, "R12");
  EXPECT_DOUBLE_EQ(m[0].p.x(), 15.0);
  EXPECT_DOUBLE_EQ(m[1].p.y(), 52.5);
  SaveMarkers(d / "b.csv", m);
  const std::vector<Marker> back = LoadMarkers(d / "b.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[1].p.z(), 60.0);
  WriteText(d / "header_only.csv", "id,x,y,z\n");
  EXPECT_TRUE(LoadMarkers(d / "header_only.csv").empty());
  WriteText(d / "empty.csv", "");
  WriteText(d / "three.csv", "1,2,3\n");
  WriteText(d / "twice.csv", "5,0,0,0\n6,1,1,1\n5,2,2,2\n");
  WriteText(d / "nan.csv", "5,0,nan,0\n");
  EXPECT_NE(MessageOf([&] { LoadMarkers(d / "empty.csv"); }).find("is empty"), std::string::npos);
  EXPECT_NE(MessageOf([&] { LoadMarkers(d / "three.csv"); }).find("line 1: 3 fields; expected 4"), std::string::npos);
  EXPECT_NE(MessageOf([&] { LoadMarkers(d / "twice.csv"); }).find("line 3: marker id '5' repeats line 1"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] { LoadMarkers(d / "nan.csv"); }).find("not a finite number"), std::string::npos);
  EXPECT_NE(MessageOf([&] { LoadMarkers(d / "missing.csv"); }).find("cannot be opened"), std::string::npos);
  // Rigid alignment from shared markers; collinear markers leave a rotation free.
  std::vector<Marker> fixed = {{"a", {0, 0, 0}}, {"b", {100, 0, 0}}, {"c", {0, 80, 5}}, {"d", {50, 50, 0}}};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() << 10, -20, 30;
  std::vector<Marker> moving;
  for (const auto& f : fixed) moving.push_back({f.id, T.inverse() * f.p});
  moving.push_back({"only here", {1, 2, 3}});
  const MarkerAlignment a = AlignMarkers(moving, fixed);
  EXPECT_TRUE(a.ok);
  EXPECT_EQ(a.shared, 4);
  EXPECT_LT((a.fixed_from_moving.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  const std::vector<Marker> line = {{"a", {0, 0, 0}}, {"b", {100, 0, 0}}, {"d", {50, 0, 0}}};
  EXPECT_FALSE(AlignMarkers(line, line).ok);
}

TEST(ScanIo, SimulatedScansFolderHoldsEachScanAndItsTruePose) {
  const fs::path d = test_support::EmptyOutputDir("scan", "simulated_folder");
  SimulateOptions o;
  o.points_per_scan = 4000;
  o.markers = 6;
  o.seed = 31;
  const SimulatedScans s = SimulateScans(o);
  std::vector<std::size_t> reported;
  const std::string text = SaveSimulatedScans(d, s, [&](const fs::path&, std::size_t n) { reported.push_back(n); });
  std::ifstream in(d / "truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  EXPECT_EQ(truth, nlohmann::json::parse(text));
  ASSERT_EQ(truth["scans"].size(), s.scans.size());
  ASSERT_EQ(reported.size(), s.scans.size());
  EXPECT_EQ(truth["aperture_mm"].get<double>(), o.aperture_mm);
  for (std::size_t i = 0; i < s.scans.size(); ++i) {
    const nlohmann::json& f = truth["scans"][i];
    const PointCloud back = LoadScan(d / f["file"].get<std::string>(), ImportOptions{"mm"});
    EXPECT_EQ(back.size(), s.scans[i].size());
    EXPECT_EQ(f["points"].get<std::size_t>(), reported[i]);
    EXPECT_EQ(LoadMarkers(d / ("scan_" + std::to_string(i) + ".markers.csv")).size(), s.scans[i].markers.size());
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_EQ(f["scan_from_fixture"][r][c].get<double>(), s.scan_from_fixture[i].matrix()(r, c));
  }
}

TEST(ScanIo, BadInputSaysWhatAndWritesNothing) {
  const fs::path d = test_support::EmptyOutputDir("scan", "bad");
  WriteText(d / "empty.ply", "");
  WriteText(d / "scan.abc", "1 2 3\n");
  WriteText(d / "nan.xyz", "1 2 3\n4 nan 6\n");
  // Each through the command's entry point: a message naming the file and the
  // problem, and no output folder.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"empty.ply", "is empty"}, {"scan.abc", "unknown format '.abc'"},
      {"nan.xyz", "point 1 has a NaN"}, {"missing.ply", "does not exist"}};
  for (const auto& [file, expected] : cases) {
    const fs::path out = d / ("out_" + file);
    const std::string msg = MessageOf([&] { RunScan({d / file}, out, ScanOptions{}); });
    EXPECT_NE(msg.find(expected), std::string::npos) << file << ": " << msg;
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(out)) << file;
  }
}

TEST(ScanIo, MarkerFileCountMustMatchTheScans) {
  const fs::path d = test_support::EmptyOutputDir("scan", "marker_count");
  PointCloud c;
  c.P = Points::Random(500, 3) * 100;
  SaveScan(d / "a.ply", c);
  SaveScan(d / "b.ply", c);
  WriteText(d / "a.csv", "1,0,0,0\n");
  ScanOptions o;
  o.marker_files = {d / "a.csv"};
  const fs::path out = d / "out";
  const std::string msg = MessageOf([&] { RunScan({d / "a.ply", d / "b.ply"}, out, o); });
  EXPECT_NE(msg.find("1 marker files for 2 scans"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
}

TEST(ScanIo, PhotoScanWithoutAModelWritesNothing) {
  const fs::path d = test_support::EmptyOutputDir("scan", "photo_no_model");
  fs::create_directories(d / "model" / "sparse");
  WriteText(d / "model" / "cameras.txt", "# only cameras\n");
  fs::create_directories(d / "images");
  PhotoOptions po;
  po.marker_size_mm = 0;
  po.die_diameter_mm = 300;
  const fs::path out = d / "out" / "photos";  // its parent does not exist either
  const std::string msg = MessageOf([&] { RunPhotoScan(d / "images", d / "model", out, po, ScanOptions{}); });
  EXPECT_NE(msg.find("holds no model"), std::string::npos) << msg;
  EXPECT_NE(msg.find((d / "model").string()), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(d / "out"));
  // Nothing beside it either (no staging folder left).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 2);  // model, images
}

// COLMAP is started without a shell, in folders whose names a shell would
// misread; a COLMAP that fails or is missing is said, and nothing is written.
TEST(ScanIo, PhotoScanWhoseColmapFailsSaysSoAndWritesNothing) {
  const fs::path d = test_support::EmptyOutputDir("scan", "photo colmap 'fails'");
  fs::create_directories(d / "images");
  for (const char* name : {"a.png", "b.png", "c.png"}) WriteText(d / "images" / name, "not looked at");
  PhotoOptions po;
  po.marker_size_mm = 0;
  po.die_diameter_mm = 300;
  const fs::path out = d / "out";
  po.colmap_executable = "false";  // exits 1
  std::string msg;
  try {
    RunPhotoScan(d / "images", "", out, po, ScanOptions{});
  } catch (const std::exception& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("colmap feature_extractor failed (exit 1)"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  po.colmap_executable = "anamorph-no-such-colmap";
  msg = MessageOf([&] { RunPhotoScan(d / "images", "", out, po, ScanOptions{}); });
  EXPECT_NE(msg.find("cannot start 'anamorph-no-such-colmap'"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 1);  // images: no staging folder left
}

TEST(ScanIo, PhotoScanFailingAfterTheImportWritesNothing) {
  // A valid COLMAP text model (a plane and a cap, model units), scaled from the
  // die diameter; the crop then leaves too few points, so the pipeline fails
  // after the photo cloud exists (photo_points.ply used to be left behind).
  const fs::path d = test_support::EmptyOutputDir("scan", "photo_late_failure");
  fs::create_directories(d / "model");
  WriteText(d / "model" / "cameras.txt", "1 SIMPLE_PINHOLE 800 600 700 400 300\n");
  WriteText(d / "model" / "images.txt", "");
  std::ostringstream pts;
  int id = 1;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) pts << id++ << " " << i * 0.1 - 1 << " " << j * 0.1 - 1 << " 0 128 128 128 0.5\n";
  for (int i = 0; i < 100; ++i) {
    const double a = i * 0.7, r = 0.3 * std::sqrt((i + 0.5) / 100);
    pts << id++ << " " << r * std::cos(a) << " " << r * std::sin(a) << " " << 0.2 - r * r << " 200 200 200 0.5\n";
  }
  WriteText(d / "model" / "points3D.txt", pts.str());
  PhotoOptions po;
  po.marker_size_mm = 0;
  po.die_diameter_mm = 300;
  ScanOptions so;
  so.crop.box_min = Eigen::Vector3d(-1e9, -1e9, 1e8);  // keeps nothing
  so.crop.box_max = Eigen::Vector3d(1e9, 1e9, 1e9);
  const fs::path out = d / "out";
  const std::string msg = MessageOf([&] { RunPhotoScan(d / "images", d / "model", out, po, so); });
  EXPECT_NE(msg.find("points left after the crop"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out / "photo_points.ply"));
}

TEST(ScanIo, ScansThatDoNotOverlapWriteNothing) {
  const fs::path d = test_support::EmptyOutputDir("scan", "no_overlap");
  SimulateOptions o;
  o.scans = 4;
  o.overlap = 0;
  o.points_per_scan = 100000;
  o.seed = 6;  // a spurious ring rotation that the fixture's features alone do not refuse
  const SimulatedScans sim = SimulateScans(o);
  SaveScan(d / "a.ply", sim.scans[0]);
  SaveScan(d / "b.ply", sim.scans[2]);
  const fs::path out = d / "out";
  const std::string msg = MessageOf([&] { RunScan({d / "a.ply", d / "b.ply"}, out, ScanOptions{}); });
  // Refused with its evidence: by the registration's checks of the pair, or,
  // when the two sectors were laid onto each other, by the mirror check (the
  // merged mirror covers a quarter of the rim's disk).
  const bool by_registration = msg.find("scan 1 ('b.ply') does not overlap") != std::string::npos &&
                               msg.find("fixture feature cells") != std::string::npos;
  const bool by_coverage = msg.find("cover only") != std::string::npos && msg.find("of the rim's disk") != std::string::npos;
  EXPECT_TRUE(by_registration || by_coverage) << msg;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace anamorph::scan
