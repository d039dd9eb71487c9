// The photo renderer of photo_scene.h: rays from each pixel's sub-samples hit
// the dome cap, the ring top, its outer wall or the bench; the image is made
// in linear light and only then blurred, tone-mapped and quantised, as a
// camera does.
#include "photo_scene.h"

#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "anamorph/scan/marker_corners.h"

namespace anamorph::scan::test {
namespace fs = std::filesystem;
namespace {

constexpr double kWhite = 0.82, kBlack = 0.035;  // printed marker albedos

// Speckle over a square of half size `half` mm: blurred noise, or dots
// covering `density` of the area.
struct Texture {
  cv::Mat albedo;  // CV_32F
  double half = 1;
  double At(double x, double y) const {
    const double u = (x + half) / (2 * half) * albedo.cols - 0.5, v = (half - y) / (2 * half) * albedo.rows - 0.5;
    const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(v));
    if (iu < 0 || iv < 0 || iu + 1 >= albedo.cols || iv + 1 >= albedo.rows) return 0.3;
    const double fu = u - iu, fv = v - iv;
    return (1 - fu) * (1 - fv) * albedo.at<float>(iv, iu) + fu * (1 - fv) * albedo.at<float>(iv, iu + 1) +
           (1 - fu) * fv * albedo.at<float>(iv + 1, iu) + fu * fv * albedo.at<float>(iv + 1, iu + 1);
  }
};

Texture MakeTexture(double half, double blob_mm, double contrast, double density, unsigned seed) {
  const int n = 2048;
  Texture t;
  t.half = half;
  cv::Mat noise(n, n, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 1);
  const double sigma = std::max(0.7, 0.5 * blob_mm / (2 * half / n));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma);
  cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
  cv::Mat u8;
  noise.convertTo(u8, CV_8U, 255);
  cv::equalizeHist(u8, u8);
  u8.convertTo(noise, CV_32F, 1 / 255.0);
  if (density < 1) {  // dots on a plain ground
    cv::threshold(noise, noise, 1 - density, 1, cv::THRESH_BINARY);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.8);
  }
  if (density < 1) t.albedo = 0.5 + contrast * 0.5 - contrast * noise;  // dark dots on a light ground
  else t.albedo = 0.5 + contrast * (noise - 0.5);
  return t;
}

struct Marker {
  Eigen::Vector2d centre;
  double angle = 0, side = 0, quiet = 0;  // quiet: white margin, mm
  cv::Mat bits;                           // 6 x 6, 0 black / 255 white
  // Marker-image coordinates (x right, y down, 0..side) of a plane point.
  Eigen::Vector2d Local(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = p - centre;
    const double c = std::cos(angle), s = std::sin(angle);
    return Eigen::Vector2d(c * d.x() + s * d.y() + side / 2, -(-s * d.x() + c * d.y()) + side / 2);
  }
  Eigen::Vector2d World(double x, double y) const {
    const double lx = x - side / 2, ly = -(y - side / 2);
    const double c = std::cos(angle), s = std::sin(angle);
    return centre + Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
  }
};

struct Scene {
  PhotoScene p;
  double zc = 0;  // sphere centre height
  Texture dome, ring, bench;
  std::vector<Marker> markers;
  Eigen::Vector3d light;

  // Linear radiance along a ray.
  double Radiance(const Eigen::Vector3d& eye, const Eigen::Vector3d& d) const {
    const double ra = p.rim_radius_mm, rr = p.rim_radius_mm + p.ring_width_mm;
    double best = 1e300, value = 0.02;  // background: dark
    auto shade = [&](double albedo, const Eigen::Vector3d& n) { return albedo * (0.35 + 0.65 * std::max(0.0, n.dot(light))); };
    // Dome cap (z >= 0 inside the rim).
    const Eigen::Vector3d oc = eye - Eigen::Vector3d(0, 0, zc);
    const double b = oc.dot(d), c = oc.squaredNorm() - p.radius_mm * p.radius_mm, disc = b * b - c;
    if (disc > 0) {
      const double t = -b - std::sqrt(disc);
      const Eigen::Vector3d q = eye + t * d;
      if (t > 0 && q.z() >= 0 && t < best) {
        best = t;
        value = shade(dome.At(q.x(), q.y()), (q - Eigen::Vector3d(0, 0, zc)) / p.radius_mm);
      }
    }
    if (d.z() < 0) {
      // Ring top.
      const double t = -eye.z() / d.z();
      const Eigen::Vector3d q = eye + t * d;
      const double r = std::hypot(q.x(), q.y());
      if (t < best && r >= ra && r <= rr) {
        best = t;
        double albedo = ring.At(q.x(), q.y());
        for (const Marker& m : markers) {
          const Eigen::Vector2d l = m.Local(q.head<2>());
          if (l.x() < -m.quiet || l.y() < -m.quiet || l.x() > m.side + m.quiet || l.y() > m.side + m.quiet) continue;
          albedo = kWhite;
          if (l.x() >= 0 && l.y() >= 0 && l.x() < m.side && l.y() < m.side) {
            const int cx = std::min(5, static_cast<int>(l.x() / m.side * 6)), cy = std::min(5, static_cast<int>(l.y() / m.side * 6));
            albedo = m.bits.at<uchar>(cy, cx) ? kWhite : kBlack;
          }
          break;
        }
        value = shade(albedo, Eigen::Vector3d::UnitZ());
      }
      // Bench.
      if (p.bench_drop_mm > 0) {
        const double tb = (-p.bench_drop_mm - eye.z()) / d.z();
        const Eigen::Vector3d qb = eye + tb * d;
        if (tb < best && std::hypot(qb.x(), qb.y()) > rr) {
          best = tb;
          value = shade(bench.At(qb.x(), qb.y()), Eigen::Vector3d::UnitZ());
        }
      }
    }
    // Outer wall of the ring (a cylinder r = rr, -drop < z < 0), seen from outside.
    if (p.bench_drop_mm > 0) {
      const double a = d.x() * d.x() + d.y() * d.y(), bb = eye.x() * d.x() + eye.y() * d.y();
      const double cc = eye.x() * eye.x() + eye.y() * eye.y() - rr * rr, dd = bb * bb - a * cc;
      if (a > 0 && dd > 0) {
        const double t = (-bb - std::sqrt(dd)) / a;
        const Eigen::Vector3d q = eye + t * d;
        if (t > 0 && t < best && q.z() < 0 && q.z() > -p.bench_drop_mm) {
          best = t;
          const double ang = std::atan2(q.y(), q.x());
          value = shade(ring.At(ang * rr * 0.3, q.z() - 300), Eigen::Vector3d(q.x(), q.y(), 0) / rr);
        }
      }
    }
    return value;
  }
};

double SrgbEncode(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

template <class F>
void ParallelRows(int rows, F f) {
  const int n = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (int k = 0; k < n; ++k)
    pool.emplace_back([&, k] {
      for (int v = k; v < rows; v += n) f(v);
    });
  for (auto& t : pool) t.join();
}

}  // namespace

PhotoScene RandomPhotoScene(unsigned seed, int views, int width) {
  std::mt19937 rng(seed * 7919u + 17u);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  PhotoScene s;
  s.seed = seed;
  s.views = views;
  s.width = width;
  s.height = width * 3 / 4;
  s.rim_radius_mm = uni(150, 500);
  const double sag = uni(0.05, 0.15) * 2 * s.rim_radius_mm;
  s.radius_mm = (s.rim_radius_mm * s.rim_radius_mm + sag * sag) / (2 * sag);
  s.focal_px = width * uni(0.85, 1.25);
  s.markers = static_cast<int>(std::uniform_int_distribution<int>(4, 12)(rng));
  s.ring_width_mm = s.rim_radius_mm * uni(0.15, 0.3);
  // Markers 22-40 px across at the typical distance (the ring filling 90 % of the height).
  const double outer = s.rim_radius_mm + s.ring_width_mm;
  const double marker_px = uni(22, 40);
  const double px_per_mm = s.focal_px * std::sin(std::atan(0.45 * s.height / s.focal_px)) / outer;
  s.marker_mm = marker_px / px_per_mm;
  s.ring_width_mm = std::max(s.ring_width_mm, 2.2 * s.marker_mm);
  s.bench_drop_mm = rng() % 5 == 0 ? 0 : uni(0.03, 0.16) * s.rim_radius_mm;
  s.bench_density = rng() % 3 == 0 ? uni(0.15, 0.3) : 1.0;
  s.speckle_mm = uni(1.6, 3.2) / px_per_mm;  // 1.6-3.2 px blobs
  s.speckle_contrast = uni(0.45, 0.8);
  s.min_elevation_deg = uni(30, 42);
  s.max_elevation_deg = uni(58, 72);
  s.srgb = rng() % 2 == 0;
  s.blur_px = uni(0.0, 0.6);
  s.noise_dn = uni(0.3, 2.0);
  return s;
}

std::string Describe(const PhotoScene& s) {
  std::ostringstream o;
  o << "seed " << s.seed << ": R " << s.radius_mm << " mm, rim " << s.rim_radius_mm << " mm, ring " << s.ring_width_mm
    << " mm, bench " << s.bench_drop_mm << " mm (density " << s.bench_density << "), " << s.markers << " markers of "
    << s.marker_mm << " mm, " << s.views << " views " << s.width << "x" << s.height << " f " << s.focal_px << ", "
    << (s.srgb ? "sRGB" : "linear") << ", blur " << s.blur_px << " px, noise " << s.noise_dn << " DN";
  return o.str();
}

RenderedPhotos RenderPhotoScene(const PhotoScene& p, const fs::path& dir) {
  fs::create_directories(dir);
  Scene sc;
  sc.p = p;
  sc.zc = -std::sqrt(p.radius_mm * p.radius_mm - p.rim_radius_mm * p.rim_radius_mm);
  const double outer = p.rim_radius_mm + p.ring_width_mm, half = 2.2 * outer;
  sc.dome = MakeTexture(outer, p.speckle_mm, p.speckle_contrast, 1, p.seed * 3 + 1);
  sc.ring = MakeTexture(half, p.speckle_mm, p.speckle_contrast, 1, p.seed * 3 + 2);
  sc.bench = MakeTexture(half, p.speckle_mm, p.speckle_contrast, p.bench_density, p.seed * 3 + 3);
  std::mt19937 rng(p.seed * 104729u + 5u);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  sc.light = Eigen::Vector3d(uni(-0.4, 0.4), uni(-0.4, 0.4), 1).normalized();
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  RenderedPhotos out;
  const double phase = uni(0, 2 * M_PI);
  // The printed ids are the measurable ones (MarkerMeasurable), as docs/scan.md advises.
  std::vector<int> ids;
  for (int id = 0; id < 50 && static_cast<int>(ids.size()) < p.markers; ++id)
    if (MarkerMeasurable("4X4_50", id)) ids.push_back(id);
  for (int index = 0; index < p.markers; ++index) {
    const int id = ids[static_cast<std::size_t>(index)];
    Marker m;
    m.side = p.marker_mm;
    m.quiet = p.marker_mm / 6 * uni(1.0, 1.5);
    const double a = phase + 2 * M_PI * (index + uni(-0.25, 0.25)) / p.markers;
    m.centre = (p.rim_radius_mm + p.ring_width_mm / 2) * Eigen::Vector2d(std::cos(a), std::sin(a));
    m.angle = uni(0, 2 * M_PI);
    cv::aruco::drawMarker(dict, id, 6, m.bits, 1);
    std::array<Eigen::Vector3d, 4> c;
    const double xy[4][2] = {{0, 0}, {m.side, 0}, {m.side, m.side}, {0, m.side}};
    for (int k = 0; k < 4; ++k) c[k] << m.World(xy[k][0], xy[k][1]), 0;
    out.marker_corners.push_back(c);
    out.marker_ids.push_back(id);
    sc.markers.push_back(m);
  }
  const int ss = 2;
  const double fov_half = std::atan(0.45 * p.height / p.focal_px);
  cv::RNG noise(p.seed * 31 + 7);
  for (int k = 0; k < p.views; ++k) {
    const double el = (k % 2 == 0 ? p.min_elevation_deg : p.max_elevation_deg) * M_PI / 180 + uni(-0.05, 0.05);
    const double az = 2 * M_PI * (k + uni(-0.2, 0.2)) / p.views;
    // Far enough that the ring fits the frame.
    const double dist = outer / std::sin(fov_half) * uni(1.0, 1.1);
    const Eigen::Vector3d eye = dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Vector3d target(uni(-0.05, 0.05) * outer, uni(-0.05, 0.05) * outer, 0);
    const Eigen::Vector3d fwd = (target - eye).normalized();
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d down = fwd.cross(right);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().row(0) = right.transpose();
    T.linear().row(1) = down.transpose();
    T.linear().row(2) = fwd.transpose();
    T.translation() = -T.linear() * eye;
    cv::Mat lin(p.height, p.width, CV_32F);
    ParallelRows(p.height, [&](int v) {
      for (int u = 0; u < p.width; ++u) {
        double sum = 0;
        for (int s = 0; s < ss * ss; ++s) {
          // COLMAP's convention: pixel (u, v) covers [u, u+1) x [v, v+1).
          const double su = u + (s % ss + 0.5) / ss, sv = v + (s / ss + 0.5) / ss;
          const Eigen::Vector3d d =
              (fwd + right * ((su - p.width / 2.0) / p.focal_px) + down * ((sv - p.height / 2.0) / p.focal_px)).normalized();
          sum += sc.Radiance(eye, d);
        }
        lin.at<float>(v, u) = static_cast<float>(sum / (ss * ss));
      }
    });
    if (p.blur_px > 0.05) cv::GaussianBlur(lin, lin, cv::Size(0, 0), p.blur_px);
    cv::Mat img(p.height, p.width, CV_8U);
    cv::Mat n(p.height, p.width, CV_32F);
    noise.fill(n, cv::RNG::NORMAL, 0, p.noise_dn);
    for (int v = 0; v < p.height; ++v)
      for (int u = 0; u < p.width; ++u) {
        const double l = lin.at<float>(v, u);
        const double e = p.srgb ? SrgbEncode(l) : std::clamp(l, 0.0, 1.0);
        img.at<uchar>(v, u) = cv::saturate_cast<uchar>(255 * e + n.at<float>(v, u));
      }
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d.png", k);
    cv::imwrite((dir / name).string(), img);
    out.names.push_back(name);
    out.camera_from_world.push_back(T);
  }
  return out;
}

void WriteTrueModel(const PhotoScene& p, const RenderedPhotos& photos, const fs::path& dir, double mm_per_unit,
                    int dome_points) {
  fs::create_directories(dir);
  std::ofstream cams(dir / "cameras.txt");
  cams.precision(12);
  cams << "1 SIMPLE_PINHOLE " << p.width << " " << p.height << " " << p.focal_px << " " << p.width / 2.0 << " "
       << p.height / 2.0 << "\n";
  std::ofstream ims(dir / "images.txt");
  ims.precision(12);
  for (std::size_t k = 0; k < photos.names.size(); ++k) {
    const Eigen::Quaterniond q(photos.camera_from_world[k].linear());
    const Eigen::Vector3d t = photos.camera_from_world[k].translation() / mm_per_unit;
    ims << k + 1 << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << t.x() << " " << t.y() << " "
        << t.z() << " 1 " << photos.names[k] << "\n\n";
  }
  std::ofstream pts(dir / "points3D.txt");
  pts.precision(12);
  std::mt19937 rng(p.seed + 99);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.05);
  const double zc = -std::sqrt(p.radius_mm * p.radius_mm - p.rim_radius_mm * p.rim_radius_mm);
  const double rr = p.rim_radius_mm + p.ring_width_mm;
  int id = 1;
  auto put = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d m = (x + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))) / mm_per_unit;
    pts << id++ << " " << m.x() << " " << m.y() << " " << m.z() << " 128 128 128 0.5\n";
  };
  for (int i = 0; i < dome_points; ++i) {  // uniform over the cap's footprint
    const double r = p.rim_radius_mm * std::sqrt(u(rng)), a = 2 * M_PI * u(rng);
    const double x = r * std::cos(a), y = r * std::sin(a);
    put(Eigen::Vector3d(x, y, zc + std::sqrt(p.radius_mm * p.radius_mm - r * r)));
  }
  for (int i = 0; i < 6000; ++i) {
    const double r = std::sqrt(p.rim_radius_mm * p.rim_radius_mm + u(rng) * (rr * rr - p.rim_radius_mm * p.rim_radius_mm));
    const double a = 2 * M_PI * u(rng);
    put(Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0));
  }
  if (p.bench_drop_mm > 0)
    for (int i = 0; i < static_cast<int>(9000 * p.bench_density); ++i) {
      const double r = rr + u(rng) * 0.6 * rr, a = 2 * M_PI * u(rng);
      put(Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -p.bench_drop_mm));
    }
}

}  // namespace anamorph::scan::test
