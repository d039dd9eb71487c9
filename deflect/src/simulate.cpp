#include "anamorph/deflect/simulate.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "anamorph/deflect/height_field.h"
#include "photo_features.h"
#include "markers.h"
#include "anamorph/deflect/patterns.h"
#include "anamorph/mesh/staging_dir.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {
namespace {

constexpr double kPi = std::numbers::pi;

// What one camera sub-pixel sees.
struct Sample {
  enum class Kind : std::uint8_t { kDark, kScreen, kPrint } kind = Kind::kDark;
  float x = 0, y = 0;  // kScreen: screen position, px; kPrint: albedo in x
};

using Tracer = std::function<Sample(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction)>;

// Every sub-pixel of the camera, traced once; images are then cheap.
struct SampleImage {
  int width = 0, height = 0, ss = 1;
  std::vector<Sample> samples;  // (row * width + col) * ss^2 + sub
};

// Unit rays of every sub-pixel in the camera frame (undistorted once: the
// iterative undistortion is the costly part of tracing).
std::vector<Eigen::Vector3d> CameraRays(const Camera& camera, int ss) {
  Camera local = camera;
  local.world_from_camera = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> rays(static_cast<size_t>(camera.width) * camera.height * ss * ss);
  tbb::parallel_for(0, camera.height, [&](int r) {
    std::vector<Eigen::Vector2d> pixels;
    for (int c = 0; c < camera.width; ++c)
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) pixels.emplace_back(c - 0.5 + (i + 0.5) / ss, r - 0.5 + (j + 0.5) / ss);
    const auto row = local.Rays(pixels);
    std::copy(row.begin(), row.end(), rays.begin() + static_cast<long>(r) * camera.width * ss * ss);
  });
  return rays;
}

// Sharp-edged prints (markers, ChArUco squares) need many sub-pixels per
// pixel: with 2 x 2 an edge's rendered position snaps to half-pixel steps,
// which moved board corners by 0.11 px RMS (with the 10 views then taken,
// enough to leave fx uncertain by ~0.3 %); a real sensor integrates its pixel
// continuously. Rays come from the exact undistorted rays at the pixel
// corners, interpolated bilinearly (the undistortion's curvature over one
// pixel is ~1e-4 px); nothing is stored per sub-pixel.
cv::Mat IntegratePrints(const Camera& camera, int ss, const Tracer& trace, const std::function<double(const Sample&)>& radiance) {
  const int W = camera.width + 1, H = camera.height + 1;
  Camera local = camera;
  local.world_from_camera = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector2d> corner(static_cast<size_t>(W) * H);  // normalised x/z, y/z at pixel corners
  tbb::parallel_for(0, H, [&](int r) {
    std::vector<Eigen::Vector2d> pixels;
    for (int c = 0; c < W; ++c) pixels.emplace_back(c - 0.5, r - 0.5);
    const auto row = local.Rays(pixels);
    for (int c = 0; c < W; ++c) corner[static_cast<size_t>(r) * W + c] = row[c].head<2>() / row[c].z();
  });
  const Eigen::Matrix3d R = camera.world_from_camera.linear();
  cv::Mat E(camera.height, camera.width, CV_64F);
  tbb::parallel_for(0, camera.height, [&](int r) {
    for (int c = 0; c < camera.width; ++c) {
      const Eigen::Vector2d a = corner[static_cast<size_t>(r) * W + c], b = corner[static_cast<size_t>(r) * W + c + 1];
      const Eigen::Vector2d d = corner[static_cast<size_t>(r + 1) * W + c], e = corner[static_cast<size_t>(r + 1) * W + c + 1];
      double sum = 0;
      // Stratified: one sample at a random place in each sub-cell (a regular
      // grid errs the same way all along an axis-parallel edge); the seed is
      // fixed per pixel, so a render is reproducible.
      std::mt19937 jitter(static_cast<unsigned>(r) * 7919u + static_cast<unsigned>(c) * 104729u + 17u);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const double fu = (i + unit(jitter)) / ss, fv = (j + unit(jitter)) / ss;
          const Eigen::Vector2d x = (1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * d + fu * e);
          sum += radiance(trace(camera.Center(), R * Eigen::Vector3d(x.x(), x.y(), 1).normalized()));
        }
      E.at<double>(r, c) = sum / (ss * ss);
    }
  });
  return E;
}

SampleImage TraceCamera(const Camera& camera, int ss, const std::vector<Eigen::Vector3d>& camera_rays, const Tracer& trace) {
  SampleImage image{camera.width, camera.height, ss, {}};
  image.samples.resize(camera_rays.size());
  const Eigen::Matrix3d R = camera.world_from_camera.linear();
  tbb::parallel_for(size_t{0}, camera_rays.size(), [&](size_t k) { image.samples[k] = trace(camera.Center(), R * camera_rays[k]); });
  return image;
}

// Screen position (px) where a ray leaving `point` along `direction` lands.
Sample ToScreen(const Screen& screen, const Eigen::Vector3d& point, const Eigen::Vector3d& direction) {
  const auto hit = screen.Hit(point, direction);
  if (!hit) return {};
  return {Sample::Kind::kScreen, static_cast<float>(hit->x() / screen.pitch_mm), static_cast<float>(hit->y() / screen.pitch_mm)};
}

class CameraChain {
 public:
  CameraChain(const SimulateOptions& o, const FringeSpec& fringes) : o_(o), fringes_(fringes) {}

  // Linear radiance per pixel -> 8-bit photo.
  cv::Mat Photo(const SampleImage& s, const std::function<double(const Sample&)>& radiance, unsigned stream) const {
    cv::Mat E(s.height, s.width, CV_64F);
    const int n = s.ss * s.ss;
    tbb::parallel_for(0, s.height, [&](int r) {
      for (int c = 0; c < s.width; ++c) {
        double sum = 0;
        const Sample* p = &s.samples[(static_cast<size_t>(r) * s.width + c) * n];
        for (int k = 0; k < n; ++k) sum += radiance(p[k]);
        E.at<double>(r, c) = sum / n;
      }
    });
    return Expose(E, stream);
  }

  // Pixel-integrated linear radiance -> blur, response, noise, 8 bits.
  cv::Mat Expose(cv::Mat E, unsigned stream) const {
    if (o_.blur_sigma_px > 0) cv::GaussianBlur(E, E, cv::Size(0, 0), o_.blur_sigma_px, o_.blur_sigma_px, cv::BORDER_REPLICATE);
    std::mt19937 rng(o_.seed * 7919u + stream);
    std::normal_distribution<double> noise(0.0, o_.noise_dn);
    cv::Mat photo(E.rows, E.cols, CV_8UC1);
    for (int r = 0; r < E.rows; ++r)
      for (int c = 0; c < E.cols; ++c) {
        const double signal = std::clamp(o_.exposure * E.at<double>(r, c) + o_.ambient, 0.0, 1.0);
        const double dn = 255 * std::pow(signal, o_.camera_gamma) + (o_.noise_dn > 0 ? noise(rng) : 0.0);
        photo.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(std::lround(dn));
      }
    return photo;
  }

  // Radiance of a frame on the screen as seen through a mirror, prints dark (room light off).
  std::function<double(const Sample&)> Screen(const Frame& frame) const {
    return [this, frame](const Sample& s) {
      if (s.kind != Sample::Kind::kScreen) return 0.0;
      const double code = CodeValue(frame, fringes_, s.x, s.y);
      return o_.reflectance * std::pow(code / 255, o_.screen_gamma);
    };
  }
  // Prints under room light, the screen black.
  std::function<double(const Sample&)> Prints() const {
    return [this](const Sample& s) { return s.kind == Sample::Kind::kPrint ? o_.room_light * s.x : 0.0; };
  }

 private:
  const SimulateOptions& o_;
  const FringeSpec& fringes_;
};

Eigen::Isometry3d LookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z.y() * z;
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

// A printed marker lying on the plane z = surface, seen from above; nullopt off its paper.
std::optional<double> MarkerAlbedo(const std::vector<Marker>& markers, const std::vector<cv::Mat>& bitmaps, double x, double y,
                                   double paper_margin_mm) {
  for (size_t m = 0; m < markers.size(); ++m) {
    const Eigen::Vector3d tl = markers[m].corners[0], br = markers[m].corners[2];
    const double side = br.x() - tl.x();
    const double a = (x - tl.x()) / side, b = (tl.y() - y) / side;  // printed image coordinates, 0..1
    const double margin = paper_margin_mm / side;
    if (a < -margin || b < -margin || a > 1 + margin || b > 1 + margin) continue;
    if (a < 0 || b < 0 || a >= 1 || b >= 1) return 0.85;  // white paper around the marker
    const cv::Mat& bits = bitmaps[m];
    return bits.at<std::uint8_t>(static_cast<int>(b * bits.rows), static_cast<int>(a * bits.cols)) > 127 ? 0.85 : 0.04;
  }
  return std::nullopt;
}

// Bilinear lookup in an 8-bit texture, 0..1; texel centres at integer (u, v),
// the convention of the corners the board-to-texture map is measured with.
double Texture(const cv::Mat& t, double u, double v) {
  u = std::clamp(u, 0.0, t.cols - 1.001);
  v = std::clamp(v, 0.0, t.rows - 1.001);
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  const double a = t.at<std::uint8_t>(j, i), b = t.at<std::uint8_t>(j, i + 1);
  const double c = t.at<std::uint8_t>(j + 1, i), d = t.at<std::uint8_t>(j + 1, i + 1);
  return ((1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * c + fu * d)) / 255;
}

}  // namespace

Camera SimulateOptions::DefaultCamera() {
  Camera c;
  c.width = 640, c.height = 512;
  c.fx = c.fy = 520;
  c.cx = 319.5, c.cy = 255.5;
  c.k1 = -0.08, c.k2 = 0.02, c.p1 = 5e-4, c.p2 = -3e-4, c.k3 = 0;
  return c;
}

void SimulateOptions::Check() const {
  camera.Check();
  screen.Check();
  fringes.Check(screen);
  auto in = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) throw Error(std::string("simulate.") + field + " = " + Str(v) + ": must be in [" + Str(lo) + ", " + Str(hi) + "]");
  };
  in("reflectance", reflectance, 0.01, 1);
  in("exposure", exposure, 0.01, 100);
  in("ambient", ambient, 0, 0.5);
  in("room_light", room_light, 0, 10);
  in("screen_gamma", screen_gamma, 0.3, 4);
  in("camera_gamma", camera_gamma, 0.3, 3);
  in("blur_sigma_px", blur_sigma_px, 0, 10);
  in("noise_dn", noise_dn, 0, 50);
  in("supersample", supersample, 1, 8);
  in("print_supersample", print_supersample, 1, 16);
  in("charuco_views", charuco_views, 4, kMaxCharucoViews);
  in("reference_size_mm", reference_size_mm, 100, 5000);
  in("marker_mm", marker_mm, 10, reference_size_mm / 4);
  if ((look_at_mm - camera_position_mm).norm() < 1) throw Error("simulate.look_at_mm: must differ from camera_position_mm");
}

Rig SimulatedRig(const mesh::TriMesh& mirror, const SimulateOptions& o) {
  o.Check();
  Rig rig;
  rig.source = "simulated truth";
  rig.calibrated = true;
  rig.camera = o.camera;
  rig.camera.world_from_camera = LookAt(o.camera_position_mm, o.look_at_mm);
  rig.screen = o.screen;
  rig.fringes = o.fringes;
  // Reference markers: one at each corner of the flat mirror, printed side up.
  const double half = o.reference_size_mm / 2, c = half - o.marker_mm / 2 - o.marker_mm / 4, s = o.marker_mm / 2;
  const Eigen::Vector2d centres[4] = {{-c, c}, {c, c}, {c, -c}, {-c, -c}};
  for (int m = 0; m < 4; ++m) {
    Marker marker;
    marker.id = m;
    const Eigen::Vector2d p = centres[m];
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(-s, s), Eigen::Vector2d(s, s), Eigen::Vector2d(s, -s), Eigen::Vector2d(-s, -s)})
      marker.corners.emplace_back(p.x() + d.x(), p.y() + d.y(), rig.reference.surface_z_mm);
    rig.reference.markers.push_back(marker);
  }
  // Screen facing down at screen_z, centred on where the mirror sends the camera's rays.
  const HeightField field(mirror);
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  int hits = 0;
  for (int r = 0; r < rig.camera.height; r += 8)
    for (int col = 0; col < rig.camera.width; col += 8) {
      const Eigen::Vector3d d = rig.camera.Ray(col, r);
      const auto p = field.Intersect(rig.camera.Center(), d);
      if (!p) continue;
      const Eigen::Vector3d out = Reflect(d, field.At(p->x(), p->y())->normal);
      if (out.z() <= 1e-6) continue;
      const Eigen::Vector3d q = *p + out * ((o.screen_z_mm - p->z()) / out.z());
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
      ++hits;
    }
  if (hits < 20) throw Error("simulate: the camera sees (almost) no mirror; check camera_position_mm / look_at_mm against the mirror");
  const Eigen::Vector2d span = hi - lo, centre = 0.5 * (lo + hi);
  if (span.x() > 0.95 * rig.screen.WidthMm() || span.y() > 0.95 * rig.screen.HeightMm())
    throw Error("simulate: the reflections span " + Str(span.x()) + " x " + Str(span.y()) + " mm at z = " + Str(o.screen_z_mm) +
                " mm but the screen is " + Str(rig.screen.WidthMm()) + " x " + Str(rig.screen.HeightMm()) +
                " mm; move the screen nearer the mirror's centre of curvature or use a larger screen");
  rig.screen.world_from_screen = Eigen::Isometry3d::Identity();
  rig.screen.world_from_screen.translation() =
      Eigen::Vector3d(centre.x() - rig.screen.WidthMm() / 2, centre.y() - rig.screen.HeightMm() / 2, o.screen_z_mm);
  rig.Check();
  return rig;
}

namespace {

nlohmann::json PoseJson(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({T.linear()(r, 0), T.linear()(r, 1), T.linear()(r, 2)});
  return {{"rotation", rows}, {"translation_mm", {T.translation().x(), T.translation().y(), T.translation().z()}}};
}

// The ChArUco board photographed from o.charuco_views poses into `dir`
// (view_00.png, ...), for the intrinsic calibration. Returns the true
// camera_from_board pose of each view (board frame: OpenCV's board object
// coordinates), for tests.
nlohmann::json RenderCharucoViews(const Rig& rig, const SimulateOptions& o, const CameraChain& chain, const std::filesystem::path& dir,
                                  unsigned* stream) {
  const auto board = Board(rig.charuco);
  const double ppm = 4;  // texture px per mm
  const cv::Size tex_size(static_cast<int>(rig.charuco.squares_x * rig.charuco.square_mm * ppm),
                          static_cast<int>(rig.charuco.squares_y * rig.charuco.square_mm * ppm));
  cv::Mat texture;
  board->draw(tex_size, texture, 0, 1);
  // Board object coordinates -> texture px, measured on the drawn board itself
  // with the calibration's own corner finder (so the renderer agrees with
  // OpenCV's board layout and with the calibration's pixel convention).
  const CharucoCorners drawn = DetectCharucoCorners(texture, board);
  if (drawn.points.size() < 6) throw Error("simulate: OpenCV does not find its own ChArUco board in the drawn texture");
  std::vector<cv::Point2f> object;
  for (int id : drawn.ids) object.emplace_back(board->chessboardCorners[id].x, board->chessboardCorners[id].y);
  const cv::Mat affine = cv::estimateAffine2D(object, drawn.points);
  const double bw = rig.charuco.squares_x * rig.charuco.square_mm, bh = rig.charuco.squares_y * rig.charuco.square_mm;
  // Board centre at normalised image position (x, y) and distance z (mm), tilted
  // by rx, ry and turned by rz (deg): the frame's corners and edges are filled
  // at two distances and both tilt senses, as a user is told to do; fx, cx
  // and the distortion are only as good as this spread.
  struct View { double x, y, z, rx, ry, rz; };
  const View views[SimulateOptions::kMaxCharucoViews] = {
      {0, 0, 750, 0, 0, 0},              {-0.3, -0.22, 650, 20, -20, 5},  {0.3, -0.22, 650, 20, 20, -5},
      {-0.3, 0.22, 650, -20, -20, -5},   {0.3, 0.22, 650, -20, 20, 5},    {-0.3, -0.22, 750, -25, 20, 10},
      {0.3, -0.22, 750, -25, -20, -10},  {-0.3, 0.22, 750, 25, 20, -10},  {0.3, 0.22, 750, 25, -20, 10},
      {-0.3, 0, 700, 0, -35, 90},        {0.3, 0, 700, 0, 35, 90},        {0, -0.22, 700, 35, 0, 0},
      {0, 0.22, 700, -35, 0, 0},         {0, 0, 800, 40, 0, 0},           {0, 0, 800, 0, -40, 0},
      {0, 0, 800, 30, 30, 45},           {0, 0, 600, 0, 0, 90},           {0, 0, 560, 10, -10, 0},
      {0.15, -0.1, 650, -25, 15, -20},   {-0.15, 0.1, 850, 20, -30, 30}};
  Camera intrinsic = rig.camera;
  intrinsic.world_from_camera = Eigen::Isometry3d::Identity();
  nlohmann::json poses = nlohmann::json::array();
  for (int v = 0; v < o.charuco_views; ++v) {
    const View& w = views[v];
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(w.rz * kPi / 180, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(w.ry * kPi / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(w.rx * kPi / 180, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d centre(bw / 2, bh / 2, 0), t(w.x * w.z, w.y * w.z, w.z);
    const Eigen::Vector3d normal = R.col(2);
    Eigen::Isometry3d camera_from_board = Eigen::Isometry3d::Identity();
    camera_from_board.linear() = R;
    camera_from_board.translation() = t - R * centre;
    poses.push_back(PoseJson(camera_from_board));
    const Tracer trace = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& d) {
      const double denom = d.dot(normal);
      if (std::abs(denom) < 1e-9) return Sample{};
      const double s = (t - origin).dot(normal) / denom;
      if (s <= 0) return Sample{};
      const Eigen::Vector3d b = R.transpose() * (origin + s * d - t) + centre;  // board object coordinates
      if (b.x() < -20 || b.y() < -20 || b.x() > bw + 20 || b.y() > bh + 20) return Sample{Sample::Kind::kPrint, 0.3f, 0};
      if (b.x() < 0 || b.y() < 0 || b.x() > bw || b.y() > bh) return Sample{Sample::Kind::kPrint, 0.85f, 0};
      const double u = affine.at<double>(0, 0) * b.x() + affine.at<double>(0, 1) * b.y() + affine.at<double>(0, 2);
      const double vv = affine.at<double>(1, 0) * b.x() + affine.at<double>(1, 1) * b.y() + affine.at<double>(1, 2);
      return Sample{Sample::Kind::kPrint, static_cast<float>(0.04 + 0.81 * Texture(texture, u, vv)), 0};
    };
    const cv::Mat E = IntegratePrints(intrinsic, o.print_supersample, trace, chain.Prints());
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d.png", v);
    WritePng(dir / name, chain.Expose(E, ++*stream));
  }
  return poses;
}

}  // namespace

void Simulate(const mesh::TriMesh& mirror, const std::filesystem::path& folder, const SimulateOptions& o) {
  const Rig rig = SimulatedRig(mirror, o);
  const HeightField field(mirror);
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  StagingDir staging(folder);
  const auto root = staging.path();
  for (const char* sub : {"measure", "reference", "charuco"}) std::filesystem::create_directories(root / sub);
  const CameraChain chain(o, rig.fringes);
  unsigned stream = 0;

  say("tracing the mirror");
  const auto rays = CameraRays(rig.camera, o.supersample);
  const SampleImage dome = TraceCamera(rig.camera, o.supersample, rays, [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& d) {
    const auto p = field.Intersect(origin, d);
    if (!p) return Sample{};
    return ToScreen(rig.screen, *p, Reflect(d, field.At(p->x(), p->y())->normal));
  });
  const auto sequence = MeasurementSequence(rig.fringes);
  for (const Frame& f : sequence) WritePng(root / "measure" / (f.name + ".png"), chain.Photo(dome, chain.Screen(f), ++stream));

  say("tracing the flat reference mirror");
  std::vector<cv::Mat> bitmaps;
  const auto dictionary = Dictionary(rig.reference.dictionary, "reference.dictionary");
  for (const auto& m : rig.reference.markers) {
    cv::Mat bits;
    cv::aruco::drawMarker(dictionary, m.id, (dictionary->markerSize + 2) * 10, bits, 1);
    bitmaps.push_back(bits);
  }
  const double z0 = rig.reference.surface_z_mm, half = o.reference_size_mm / 2;
  const Tracer flat_trace = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& d) {
    if (d.z() >= 0) return Sample{};
    const Eigen::Vector3d p = origin + d * ((z0 - origin.z()) / d.z());
    if (const auto albedo = MarkerAlbedo(rig.reference.markers, bitmaps, p.x(), p.y(), o.marker_mm / 4))
      return Sample{Sample::Kind::kPrint, static_cast<float>(*albedo), 0};
    if (std::abs(p.x()) > half || std::abs(p.y()) > half) return Sample{Sample::Kind::kPrint, 0.05f, 0};  // dark floor
    return ToScreen(rig.screen, p, Reflect(d, Eigen::Vector3d::UnitZ()));
  };
  const SampleImage flat = TraceCamera(rig.camera, o.supersample, rays, flat_trace);
  const cv::Mat prints = IntegratePrints(rig.camera, o.print_supersample, flat_trace, chain.Prints());
  WritePng(root / "reference" / "markers.png", chain.Expose(prints, ++stream));
  const CameraChain reference_chain(o, rig.reference_fringes);
  for (const Frame& f : MeasurementSequence(rig.reference_fringes))
    WritePng(root / "reference" / (f.name + ".png"), reference_chain.Photo(flat, reference_chain.Screen(f), ++stream));
  for (const Frame& f : GreySequence(rig)) WritePng(root / "reference" / (f.name + ".png"), chain.Photo(flat, chain.Screen(f), ++stream));

  say("rendering the ChArUco views");
  const nlohmann::json charuco_poses = RenderCharucoViews(rig, o, chain, root / "charuco", &stream);

  SaveRig(root / "true_rig.json", rig);
  SaveRig(root / "rig.json", rig);
  nlohmann::json sim = {{"reflectance", o.reflectance}, {"exposure", o.exposure},         {"ambient", o.ambient},
                        {"room_light", o.room_light},   {"screen_gamma", o.screen_gamma}, {"camera_gamma", o.camera_gamma},
                        {"blur_sigma_px", o.blur_sigma_px}, {"noise_dn", o.noise_dn},     {"supersample", o.supersample},
                        {"print_supersample", o.print_supersample}, {"charuco_views", o.charuco_views}, {"seed", o.seed},
                        {"mirror_vertices", mirror.NumVertices()},  {"charuco_camera_from_board", charuco_poses}};
  WriteTextAtomically(root / "simulation.json", sim.dump(2) + "\n");
  staging.Commit();
  say("wrote " + folder.string());
}

}  // namespace anamorph::deflect
