// Photos through the real COLMAP program: a speckled dome with ArUco markers
// on the ring plane is rendered here (ray-sphere/plane, pinhole camera), then
// reconstructed, scaled from the markers and fitted.
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/scan/fit.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::scan {
namespace {
namespace fs = std::filesystem;

constexpr double kR = 400;           // dome sphere radius, mm
constexpr double kAperture = 150;    // dome rim radius, mm
constexpr double kMarker = 40;       // marker side, mm
constexpr double kPlaneHalf = 330;   // textured plane half size, mm
constexpr int kW = 800, kH = 600;
constexpr double kF = 700;

cv::Mat Speckle(int size, unsigned seed) {
  cv::Mat noise(size, size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U, 255);
  cv::equalizeHist(out, out);
  return out;
}

// Plane texture: speckle with 8 markers around the dome.
cv::Mat PlaneTexture(int size) {
  cv::Mat tex = Speckle(size, 11);
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const double px_per_mm = size / (2 * kPlaneHalf);
  for (int id = 0; id < 8; ++id) {
    const double a = 2 * M_PI * id / 8 + 0.2;
    const double cx = 230 * std::cos(a), cy = 230 * std::sin(a);
    const int side = static_cast<int>(std::round(kMarker * px_per_mm));
    const int border = static_cast<int>(std::round(8 * px_per_mm));
    cv::Mat m;
    cv::aruco::drawMarker(dict, id, side, m, 1);
    const int u = static_cast<int>(std::round((cx + kPlaneHalf) * px_per_mm)) - side / 2;
    const int v = static_cast<int>(std::round((kPlaneHalf - cy) * px_per_mm)) - side / 2;
    tex(cv::Rect(u - border, v - border, side + 2 * border, side + 2 * border)).setTo(255);
    m.copyTo(tex(cv::Rect(u, v, side, side)));
  }
  return tex;
}

double Sample(const cv::Mat& tex, double x, double y) {  // bilinear, mm over the plane square
  const double u = (x + kPlaneHalf) / (2 * kPlaneHalf) * tex.cols - 0.5, v = (kPlaneHalf - y) / (2 * kPlaneHalf) * tex.rows - 0.5;
  const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(v));
  if (iu < 0 || iv < 0 || iu + 1 >= tex.cols || iv + 1 >= tex.rows) return 40;
  const double fu = u - iu, fv = v - iv;
  return (1 - fu) * (1 - fv) * tex.at<uchar>(iv, iu) + fu * (1 - fv) * tex.at<uchar>(iv, iu + 1) +
         (1 - fu) * fv * tex.at<uchar>(iv + 1, iu) + fu * fv * tex.at<uchar>(iv + 1, iu + 1);
}

void Render(const fs::path& dir) {
  const cv::Mat plane = PlaneTexture(2400), dome = Speckle(2400, 5);
  const double zc = -std::sqrt(kR * kR - kAperture * kAperture);  // sphere centre below the plane
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.2, 1).normalized();
  int index = 0;
  for (int ring = 0; ring < 2; ++ring) {
    const int views = ring == 0 ? 8 : 6;
    const double elevation = (ring == 0 ? 62 : 42) * M_PI / 180, dist = ring == 0 ? 620 : 700;
    for (int k = 0; k < views; ++k) {
      const double az = 2 * M_PI * k / views + ring * 0.3;
      const Eigen::Vector3d eye(dist * std::cos(elevation) * std::cos(az), dist * std::cos(elevation) * std::sin(az),
                                dist * std::sin(elevation));
      const Eigen::Vector3d target(0, 0, 10);
      const Eigen::Vector3d fwd = (target - eye).normalized();
      const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
      const Eigen::Vector3d down = fwd.cross(right);
      cv::Mat img(kH, kW, CV_8U);
      for (int v = 0; v < kH; ++v)
        for (int u = 0; u < kW; ++u) {
          double sum = 0;  // 2 x 2 supersampling
          for (int s = 0; s < 4; ++s) {
          const double su = u + 0.25 + 0.5 * (s % 2), sv = v + 0.25 + 0.5 * (s / 2);
          const Eigen::Vector3d d = (fwd + right * ((su - kW / 2.0) / kF) + down * ((sv - kH / 2.0) / kF)).normalized();
          double value = 30;
          // Sphere cap above the plane.
          const Eigen::Vector3d oc = eye - Eigen::Vector3d(0, 0, zc);
          const double b = oc.dot(d), c = oc.squaredNorm() - kR * kR, disc = b * b - c;
          bool hit = false;
          if (disc > 0) {
            const double t = -b - std::sqrt(disc);
            const Eigen::Vector3d p = eye + t * d;
            if (t > 0 && p.z() >= 0) {
              const Eigen::Vector3d n = (p - Eigen::Vector3d(0, 0, zc)) / kR;
              value = Sample(dome, p.x(), p.y()) * (0.35 + 0.65 * std::max(0.0, n.dot(light)));
              hit = true;
            }
          }
          if (!hit && d.z() < 0) {
            const double t = -eye.z() / d.z();
            const Eigen::Vector3d p = eye + t * d;
            if (std::hypot(p.x(), p.y()) > kAperture) value = Sample(plane, p.x(), p.y()) * (0.35 + 0.65 * light.z());
          }
          sum += value;
          }
          img.at<uchar>(v, u) = static_cast<uchar>(std::clamp(sum / 4, 0.0, 255.0));
        }
      char name[32];
      std::snprintf(name, sizeof name, "view_%02d.png", index++);
      anamorph::WritePng(dir / name, img);
    }
  }
}

TEST(ScanPhotos, ColmapDomeRadiusWithinOnePercent) {
  const fs::path root = fs::path(ANAMORPH_BINARY_DIR) / "test_out" / "scan" / "photos";
  fs::remove_all(root);
  fs::create_directories(root / "images");
  Render(root / "images");
  PhotoOptions po;
  po.colmap_executable = ANAMORPH_TEST_COLMAP;
  po.camera_model = "SIMPLE_PINHOLE";
  po.camera_params = std::to_string(kF) + "," + std::to_string(kW / 2.0) + "," + std::to_string(kH / 2.0);
  po.marker_size_mm = kMarker;
  po.upsample = true;  // 800 x 600 photos: the features of the doubled image too
  const PhotoResult pr = ReconstructPhotos(root / "images", root / "colmap", po);
  EXPECT_GE(pr.images_registered, 10);
  EXPECT_GE(pr.markers, 4);
  EXPECT_LT(pr.marker_side_spread, 0.02);
  // Scaled cloud -> the usual pipeline (one scan, bench plane removed, mirror fitted).
  ScanOptions o;
  o.registration.assume_aligned = true;
  o.fit.max_order = 4;
  o.die_diameter_mm = 2 * kAperture - 10;  // crop to the dome (the die circle), away from the rim
  o.fit.robust_scale_mm = 0.3;
  const ScanResult r = ProcessScans({pr.cloud}, o);
  std::cout << "photos: " << pr.cloud.size() << " points, " << pr.markers << " markers, scale " << pr.mm_per_unit
            << " mm/unit, R = " << r.fit.sphere_radius_mm << " mm (truth " << kR << ", "
            << 100 * (r.fit.sphere_radius_mm / kR - 1) << " %), fit rms " << r.fit.rms_mm << ", " << r.fit.aperture
            << " aperture, coverage disk " << r.fit.disk_coverage << " rectangle " << r.fit.rect_coverage << "\n";
  EXPECT_NEAR(r.fit.sphere_radius_mm, kR, 0.01 * kR);  // the bound: within 1 %
  EXPECT_EQ(r.fit.aperture, "round");                  // the sparse cloud is not taken for a rectangle
  EXPECT_TRUE(r.fit.height_field);
}

TEST(ScanPhotos, FolderWithoutModelIsRejected) {
  const fs::path d = fs::path(ANAMORPH_BINARY_DIR) / "test_out" / "scan" / "no_model";
  fs::remove_all(d);
  fs::create_directories(d / "sparse");
  std::ofstream(d / "cameras.txt") << "# only cameras\n";
  try {
    LoadColmapModel(d);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds no model"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::scan
