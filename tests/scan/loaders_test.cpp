// Scan import readers against files written by PCL (PCD ascii, binary,
// binary_compressed; PLY) and hand-written COLMAP models, plus malformed
// copies that must give an anamorph::Error naming the file.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/photos.h"
#include "test_support.h"

namespace anamorph::scan {
namespace {
namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) { return ReadFileBytes(p, "test file"); }

void WriteAll(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

pcl::PointCloud<pcl::PointXYZINormal> Sample(int n) {
  pcl::PointCloud<pcl::PointXYZINormal> c;
  for (int i = 0; i < n; ++i) {
    pcl::PointXYZINormal p;
    p.x = 0.5f * i, p.y = -1.25f * i, p.z = 100.0f + i;
    p.normal_x = 0, p.normal_y = 0.6f, p.normal_z = 0.8f;
    p.intensity = static_cast<float>(i % 7);
    p.curvature = 0.01f;
    c.push_back(p);
  }
  return c;
}

TEST(ScanLoaders, PcdInAllThreeEncodingsReadsWhatPclWrote) {
  const fs::path d = test_support::EmptyOutputDir("scan_loaders", "pcd");
  const auto cloud = Sample(300);
  pcl::PCDWriter writer;
  for (const char* name : {"ascii.pcd", "binary.pcd", "compressed.pcd"}) {
    const fs::path p = d / name;
    if (name[0] == 'a') writer.writeASCII(p.string(), cloud, 8);
    if (name[0] == 'b') writer.writeBinary(p.string(), cloud);
    if (name[0] == 'c') writer.writeBinaryCompressed(p.string(), cloud);
    const PointCloud back = LoadScan(p, {.units = "mm"});
    ASSERT_EQ(back.size(), 300) << name;
    ASSERT_TRUE(back.HasNormals()) << name;
    ASSERT_TRUE(back.HasIntensity()) << name;
    for (int i : {0, 17, 299}) {
      EXPECT_EQ(back.P.row(i), Eigen::RowVector3d(0.5 * i, -1.25 * i, 100.0 + i)) << name << " point " << i;
      EXPECT_NEAR(back.N(i, 2), 0.8, 1e-7) << name;
      EXPECT_EQ(back.intensity[i], i % 7) << name;
    }
  }
}

TEST(ScanLoaders, PlyWrittenByPclAndBySaveScanReadsBack) {
  const fs::path d = test_support::EmptyOutputDir("scan_loaders", "ply");
  pcl::io::savePLYFileBinary((d / "pcl.ply").string(), Sample(50));
  const PointCloud a = LoadScan(d / "pcl.ply", {.units = "mm"});
  ASSERT_EQ(a.size(), 50);
  EXPECT_EQ(a.P.row(49), Eigen::RowVector3d(24.5, -61.25, 149));
  ASSERT_TRUE(a.HasNormals());
  SaveScan(d / "ours.ply", a);
  const PointCloud b = LoadScan(d / "ours.ply", {.units = "mm"});
  EXPECT_EQ(b.P, a.P);
  EXPECT_EQ(b.N, a.N);
  // The file PCL reads too.
  pcl::PointCloud<pcl::PointXYZ> pcl_back;
  ASSERT_EQ(pcl::io::loadPLYFile((d / "ours.ply").string(), pcl_back), 0);
  ASSERT_EQ(pcl_back.size(), 50u);
  EXPECT_EQ(pcl_back[49].z, 149.0f);
}

TEST(ScanLoaders, MalformedPcdIsAnErrorNamingTheFile) {
  const fs::path d = test_support::EmptyOutputDir("scan_loaders", "bad_pcd");
  pcl::PCDWriter writer;
  writer.writeBinaryCompressed((d / "c.pcd").string(), Sample(40));
  writer.writeBinary((d / "b.pcd").string(), Sample(40));
  writer.writeASCII((d / "a.pcd").string(), Sample(10));
  int errors = 0;
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    const std::string good = ReadAll(d / name);
    std::vector<std::string> variants;
    for (std::size_t n = 0; n < good.size(); n += 3) variants.push_back(good.substr(0, n));
    for (std::size_t i = 0; i < good.size(); i += 2) {
      std::string flipped = good;
      flipped[i] = static_cast<char>(flipped[i] ^ 0xFF);
      variants.push_back(flipped);
    }
    for (const std::string& data : variants) {
      try {
        const PointCloud c = ParseScan(data, ".pcd", "scan file 'x.pcd'");
        EXPECT_GT(c.size(), 0);
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'x.pcd'"), std::string::npos) << e.what();
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 100);
  // A lying POINTS is refused before allocating.
  std::string lie = ReadAll(d / "b.pcd");
  const std::size_t at = lie.find("POINTS 40");
  lie.replace(at, 9, "POINTS 2000000000");
  lie.replace(lie.find("WIDTH 40"), 8, "WIDTH 2000000000");
  std::string message;
  try {
    ParseScan(lie, ".pcd", "scan file 'x.pcd'");
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("declares 2000000000 points"), std::string::npos) << message;
}

template <typename T>
void Put(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof v);
}

TEST(ScanLoaders, ColmapTextAndBinaryModelsReadTheSameAndCorruptOnesAreRefused) {
  const fs::path text = test_support::EmptyOutputDir("scan_loaders", "colmap_txt"), bin = test_support::EmptyOutputDir("scan_loaders", "colmap_bin");
  WriteAll(text / "cameras.txt", "# Camera list\n1 SIMPLE_RADIAL 640 480 500 320 240 0.01\n");
  WriteAll(text / "images.txt", "# Image list\n7 1 0 0 0 0.5 0 2 1 img 01.jpg\n100.5 200 -1\n");
  WriteAll(text / "points3D.txt", "# points\n3 1 2 3 255 0 0 0.25 7 0\n4 -1 -2 -3 0 0 0 0.5\n");
  std::string cameras, images, points;
  Put<std::uint64_t>(&cameras, 1);
  Put<std::int32_t>(&cameras, 1), Put<std::int32_t>(&cameras, 2);
  Put<std::uint64_t>(&cameras, 640), Put<std::uint64_t>(&cameras, 480);
  for (double v : {500.0, 320.0, 240.0, 0.01}) Put(&cameras, v);
  Put<std::uint64_t>(&images, 1);
  Put<std::int32_t>(&images, 7);
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 2.0}) Put(&images, v);
  Put<std::int32_t>(&images, 1);
  images += std::string("img 01.jpg") + '\0';
  Put<std::uint64_t>(&images, 1);
  for (double v : {100.5, 200.0}) Put(&images, v);
  Put<std::int64_t>(&images, -1);
  Put<std::uint64_t>(&points, 2);
  for (int p = 0; p < 2; ++p) {
    Put<std::uint64_t>(&points, 3 + p);
    for (double v : {1.0, 2.0, 3.0}) Put(&points, p ? -v : v);
    points += std::string(3, '\0');
    Put(&points, p ? 0.5 : 0.25);
    Put<std::uint64_t>(&points, 1 - p);
    if (p == 0) Put<std::int32_t>(&points, 7), Put<std::int32_t>(&points, 0);
  }
  WriteAll(bin / "cameras.bin", cameras);
  WriteAll(bin / "images.bin", images);
  WriteAll(bin / "points3D.bin", points);
  for (const fs::path& dir : {text, bin}) {
    const ColmapModel m = LoadColmapModel(dir);
    ASSERT_EQ(m.cameras.size(), 1u) << dir;
    EXPECT_EQ(m.cameras[0].model, "SIMPLE_RADIAL");
    EXPECT_EQ(m.cameras[0].params, (std::vector<double>{500, 320, 240, 0.01}));
    ASSERT_EQ(m.images.size(), 1u);
    EXPECT_EQ(m.images[0].name, "img 01.jpg");
    EXPECT_EQ(m.images[0].camera_from_world.translation(), Eigen::Vector3d(0.5, 0, 2));
    ASSERT_EQ(m.points.rows(), 2);
    EXPECT_EQ(m.points.row(1), Eigen::RowVector3d(-1, -2, -3));
    EXPECT_EQ(m.errors[0], 0.25);
  }
  auto message = [](const fs::path& dir) {
    try {
      LoadColmapModel(dir);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Text: a camera with too few parameters, an image of an unknown camera.
  WriteAll(text / "cameras.txt", "1 SIMPLE_RADIAL 640 480 500 320\n");
  EXPECT_NE(message(text).find("cameras.txt' line 1: camera model SIMPLE_RADIAL has 4 parameters, the line gives 2"),
            std::string::npos)
      << message(text);
  WriteAll(text / "cameras.txt", "2 SIMPLE_RADIAL 640 480 500 320 240 0\n");
  EXPECT_NE(message(text).find("uses camera 1, which the cameras file does not have"), std::string::npos);
  WriteAll(text / "cameras.txt", "1 SIMPLE_RADIAL 640 480 500 320 240 0\n");
  WriteAll(text / "points3D.txt", "3 1 two 3 255 0 0 0.25\n");
  EXPECT_NE(message(text).find("points3D.txt' line 1: coordinate 'two' is not a finite number"), std::string::npos);
  // Binary: a lying point count, and every truncation.
  std::string lying = points;
  const std::uint64_t huge = std::uint64_t{1} << 60;
  std::memcpy(lying.data(), &huge, 8);
  WriteAll(bin / "points3D.bin", lying);
  EXPECT_NE(message(bin).find("declares 1152921504606846976 points"), std::string::npos) << message(bin);
  for (std::size_t n = 0; n < points.size(); ++n) {
    WriteAll(bin / "points3D.bin", points.substr(0, n));
    const std::string m = message(bin);
    EXPECT_NE(m.find("points3D.bin'"), std::string::npos) << n << ": " << m;
  }
  for (std::size_t n = 0; n < images.size(); ++n) {
    WriteAll(bin / "points3D.bin", points);
    WriteAll(bin / "images.bin", images.substr(0, n));
    EXPECT_NE(message(bin).find("images.bin'"), std::string::npos) << n << ": " << message(bin);
  }
}

}  // namespace
}  // namespace anamorph::scan
