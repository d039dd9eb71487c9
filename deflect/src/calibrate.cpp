#include "anamorph/deflect/calibrate.h"

#include "phase.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "markers.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {
namespace {

Eigen::Isometry3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  cv::cv2eigen(R, r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = r;
  T.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return T;
}

double Rms(const std::vector<cv::Point3f>& object, const std::vector<cv::Point2f>& image, const cv::Mat& rvec, const cv::Mat& tvec,
           const cv::Mat& K, const cv::Mat& D) {
  std::vector<cv::Point2f> projected;
  cv::projectPoints(object, rvec, tvec, K, D, projected);
  double sum = 0;
  for (size_t i = 0; i < image.size(); ++i) sum += std::pow(cv::norm(projected[i] - image[i]), 2);
  return image.empty() ? 0 : std::sqrt(sum / image.size());
}

}  // namespace

void CalibrateOptions::Check() const {
  if (min_views < 3) throw Error("calibrate.min_views = " + std::to_string(min_views) + ": must be >= 3");
  if (min_corners_per_view < 6) throw Error("calibrate.min_corners_per_view = " + std::to_string(min_corners_per_view) + ": must be >= 6");
  if (correspondence_step < 1) throw Error("calibrate.correspondence_step = " + std::to_string(correspondence_step) + ": must be >= 1");
  phase.Check();
}

namespace {

using Say = std::function<void(const std::string&)>;

// OpenCV's camera matrix and distortion (k1 k2 p1 p2 [k3]).
struct CameraMatrices {
  cv::Mat K, D;
};

// 1. Intrinsics from the ChArUco views in FOLDER/charuco.
CameraMatrices CalibrateIntrinsics(const std::filesystem::path& folder, const CalibrateOptions& o, const Say& say, Rig* rig,
                                   CalibrationReport* rep) {
  const auto board = Board(rig->charuco);
  std::vector<std::filesystem::path> views;
  if (std::filesystem::is_directory(folder / "charuco"))
    for (const auto& e : std::filesystem::directory_iterator(folder / "charuco"))
      if (e.path().extension() == ".png" || e.path().extension() == ".jpg") views.push_back(e.path());
  std::sort(views.begin(), views.end());
  std::vector<cv::Mat> all_corners, all_ids;
  cv::Size size;
  for (const auto& file : views) {
    const cv::Mat image = ReadGreyImage(file);
    if (size.area() == 0) size = image.size();
    if (image.size() != size) throw Error(file.string() + ": differs in size from the other ChArUco views");
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, board->dictionary, corners, ids);
    if (ids.empty()) continue;
    cv::Mat chess, chess_ids;
    cv::aruco::interpolateCornersCharuco(corners, ids, image, board, chess, chess_ids);
    if (chess.total() < static_cast<size_t>(o.min_corners_per_view)) continue;
    all_corners.push_back(chess);
    all_ids.push_back(chess_ids);
  }
  if (static_cast<int>(all_corners.size()) < o.min_views)
    throw Error((folder / "charuco").string() + ": only " + std::to_string(all_corners.size()) + " of " + std::to_string(views.size()) +
                " ChArUco views show >= " + std::to_string(o.min_corners_per_view) + " board corners; " + std::to_string(o.min_views) +
                " are needed. Photograph the board (rig.json's charuco: " + std::to_string(rig->charuco.squares_x) + " x " +
                std::to_string(rig->charuco.squares_y) + " squares, " + rig->charuco.dictionary + ") at several tilts, filling the frame");
  rig->camera.width = size.width, rig->camera.height = size.height;
  CameraMatrices m;
  cv::Mat& K = m.K;
  cv::Mat& D = m.D;
  std::vector<cv::Mat> rvecs, tvecs;
  rep->intrinsics_rms_px = cv::aruco::calibrateCameraCharuco(all_corners, all_ids, board, size, K, D, rvecs, tvecs, cv::CALIB_FIX_K3);
  rep->views_used = static_cast<int>(all_corners.size());
  say("intrinsics from " + std::to_string(rep->views_used) + " views, rms " + Str(rep->intrinsics_rms_px) + " px");
  rig->camera.fx = K.at<double>(0, 0), rig->camera.fy = K.at<double>(1, 1);
  rig->camera.cx = K.at<double>(0, 2), rig->camera.cy = K.at<double>(1, 2);
  rig->camera.k1 = D.at<double>(0), rig->camera.k2 = D.at<double>(1), rig->camera.p1 = D.at<double>(2), rig->camera.p2 = D.at<double>(3);
  rig->camera.k3 = D.total() > 4 ? D.at<double>(4) : 0;
  return m;
}

// 2. Camera pose from the reference markers.
void CalibrateCameraPose(const std::filesystem::path& folder, const CameraMatrices& camera, const Say& say, Rig* rig,
                         CalibrationReport* rep) {
  const cv::Mat &K = camera.K, &D = camera.D;
  if (rig->reference.markers.empty())
    throw Error((folder / "rig.json").string() + ": reference.markers is empty; list the markers on the flat reference mirror (id and corners_mm)");
  const auto dictionary = Dictionary(rig->reference.dictionary, "reference.dictionary");
  const cv::Mat marker_photo = ReadGreyImage(folder / "reference" / "markers.png");
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  auto params = cv::aruco::DetectorParameters::create();
  // Sub-pixel corner search would catch the markers' inner bits at this size; contour fitting does not.
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_CONTOUR;
  cv::aruco::detectMarkers(marker_photo, dictionary, corners, ids, params);
  std::map<int, size_t> found;
  for (size_t i = 0; i < ids.size(); ++i) found[ids[i]] = i;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::string missing;
  for (const auto& m : rig->reference.markers) {
    const auto it = found.find(m.id);
    if (it == found.end()) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(m.id);
      continue;
    }
    for (int c = 0; c < 4; ++c) {
      object.emplace_back(static_cast<float>(m.corners[c].x()), static_cast<float>(m.corners[c].y()), static_cast<float>(m.corners[c].z()));
      image.push_back(corners[it->second][c]);
    }
  }
  rep->markers_found = static_cast<int>(object.size() / 4);
  if (rep->markers_found < 3)
    throw Error((folder / "reference" / "markers.png").string() + ": missing markers: found " + std::to_string(rep->markers_found) + " of the " +
                std::to_string(rig->reference.markers.size()) + " reference markers (" + rig->reference.dictionary + "), not found: " + missing +
                "; at least 3 are needed for the camera pose. Light the markers and keep them all in view");
  cv::Mat rvec, tvec;
  cv::solvePnP(object, image, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE);
  cv::solvePnPRefineLM(object, image, K, D, rvec, tvec);
  rep->markers_rms_px = Rms(object, image, rvec, tvec, K, D);
  const Eigen::Isometry3d camera_from_world = FromRvecTvec(rvec, tvec);
  rig->camera.world_from_camera = camera_from_world.inverse();
  say("camera pose from " + std::to_string(rep->markers_found) + " markers, rms " + Str(rep->markers_rms_px) + " px");
}

// 3. Screen pose from the fringes seen in the flat mirror.
void CalibrateScreenPose(const std::filesystem::path& folder, const CalibrateOptions& o, const CameraMatrices& m, const Say& say,
                         Rig* rig, CalibrationReport* rep) {
  const cv::Mat &K = m.K, &D = m.D;
  const ResponseCurve response = FitResponse(folder / "reference", *rig, o.phase);
  const ScreenMap map = DecodeScreen(folder / "reference", *rig, rig->reference_fringes, response, o.phase);
  std::vector<cv::Point3f> screen_points;
  std::vector<cv::Point2f> pixels;
  for (int r = 0; r < map.x_px.rows; r += o.correspondence_step)
    for (int c = 0; c < map.x_px.cols; c += o.correspondence_step) {
      const double x = map.x_px.at<double>(r, c), y = map.y_px.at<double>(r, c);
      if (!std::isfinite(x)) continue;
      // Virtual screen coordinates (x, -y): mirroring makes the screen frame left-handed.
      screen_points.emplace_back(static_cast<float>(x * rig->screen.pitch_mm), static_cast<float>(-y * rig->screen.pitch_mm), 0.f);
      pixels.emplace_back(static_cast<float>(c), static_cast<float>(r));
    }
  if (screen_points.size() < 100)
    throw Error((folder / "reference").string() + ": the flat mirror shows the screen at only " + std::to_string(screen_points.size()) +
                " pixels; place the reference mirror so the camera sees the screen in it");
  // Pixels on the reflection's rim mix screen and dark room and decode wrongly: fit robustly.
  cv::Mat srvec, stvec;
  std::vector<int> inliers;
  cv::solvePnPRansac(screen_points, pixels, K, D, srvec, stvec, false, 500, 1.0f, 0.999, inliers, cv::SOLVEPNP_EPNP);
  if (inliers.size() < screen_points.size() / 2)
    throw Error((folder / "reference").string() + ": only " + std::to_string(inliers.size()) + " of " + std::to_string(screen_points.size()) +
                " reflected screen points fit one screen plane; check reference_fringes and that the reference mirror is flat");
  std::vector<cv::Point3f> inlier_points;
  std::vector<cv::Point2f> inlier_pixels;
  for (int i : inliers) inlier_points.push_back(screen_points[i]), inlier_pixels.push_back(pixels[i]);
  screen_points.swap(inlier_points);
  pixels.swap(inlier_pixels);
  cv::solvePnPRefineLM(screen_points, pixels, K, D, srvec, stvec);
  rep->screen_points = static_cast<int>(screen_points.size());
  rep->screen_rms_px = Rms(screen_points, pixels, srvec, stvec, K, D);
  const Eigen::Isometry3d world_from_virtual = rig->camera.world_from_camera * FromRvecTvec(srvec, stvec);
  // Reflection about z = z0: X' = D X + (0, 0, 2 z0), D = diag(1, 1, -1); virtual axes F = diag(1, -1, 1).
  const Eigen::Matrix3d Dm = Eigen::Vector3d(1, 1, -1).asDiagonal(), F = Eigen::Vector3d(1, -1, 1).asDiagonal();
  Eigen::Isometry3d world_from_screen = Eigen::Isometry3d::Identity();
  world_from_screen.linear() = Dm * world_from_virtual.linear() * F;
  world_from_screen.translation() = Dm * (world_from_virtual.translation() - Eigen::Vector3d(0, 0, 2 * rig->reference.surface_z_mm));
  rig->screen.world_from_screen = world_from_screen;
  say("screen pose from " + std::to_string(rep->screen_points) + " reflected points, rms " + Str(rep->screen_rms_px) + " px");
}

}  // namespace

Rig Calibrate(const std::filesystem::path& folder, const CalibrateOptions& o, CalibrationReport* report) {
  o.Check();
  const Say say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  Rig rig = LoadRig(folder / "rig.json");
  CalibrationReport local;
  CalibrationReport* rep = report ? report : &local;
  const CameraMatrices m = CalibrateIntrinsics(folder, o, say, &rig, rep);
  CalibrateCameraPose(folder, m, say, &rig, rep);
  rig.calibrated = true;  // the camera is, and the screen map needs only the camera size
  CalibrateScreenPose(folder, o, m, say, &rig, rep);
  rig.source = "calibrated";
  rig.calibration_rms_px = rep->intrinsics_rms_px;
  rig.Check();
  return rig;
}

}  // namespace anamorph::deflect
