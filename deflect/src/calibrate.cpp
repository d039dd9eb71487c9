#include "anamorph/deflect/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "joint_refinement.h"
#include "markers.h"
#include "phase.h"
#include "photo_features.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/statistics.h"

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
  if (!(corner_outlier_px > 0)) throw Error("calibrate.corner_outlier_px = " + Str(corner_outlier_px) + ": must be > 0");
  if (screen_rim_px < 0) throw Error("calibrate.screen_rim_px = " + std::to_string(screen_rim_px) + ": must be >= 0");
  if (correspondence_step < 1) throw Error("calibrate.correspondence_step = " + std::to_string(correspondence_step) + ": must be >= 1");
  phase.Check();
}

namespace {

using Say = std::function<void(const std::string&)>;

// OpenCV's camera matrix and distortion (k1 k2 p1 p2 [k3]).
struct CameraMatrices {
  cv::Mat K, D;
};

// 1. Intrinsics from the ChArUco views in FOLDER/charuco; the views (with the
// corners kept) go into `obs` for the refinement.
CameraMatrices CalibrateIntrinsics(const std::filesystem::path& folder, const CalibrateOptions& o, const Say& say, Rig* rig,
                                   CalibrationReport* rep, CalibrationObservations* obs) {
  const auto board = Board(rig->charuco);
  std::vector<std::filesystem::path> views;
  if (std::filesystem::is_directory(folder / "charuco"))
    for (const auto& e : std::filesystem::directory_iterator(folder / "charuco"))
      if (e.path().extension() == ".png" || e.path().extension() == ".jpg") views.push_back(e.path());
  std::sort(views.begin(), views.end());
  std::vector<CharucoCorners> found;
  cv::Size size;
  const auto detect = [&](const UndistortedPixels* u) {
    found.clear();
    for (const auto& file : views) {
      const cv::Mat image = ReadGreyImage(file);
      if (size.area() == 0) size = image.size();
      if (image.size() != size) throw Error(file.string() + ": differs in size from the other ChArUco views");
      CharucoCorners corners = DetectCharucoCorners(image, board, u);
      if (corners.points.size() < static_cast<size_t>(o.min_corners_per_view)) continue;
      found.push_back(std::move(corners));
    }
  };
  const auto enough_views = [&] {
    if (static_cast<int>(found.size()) < o.min_views)
      throw Error((folder / "charuco").string() + ": only " + std::to_string(found.size()) + " of " + std::to_string(views.size()) +
                  " ChArUco views show >= " + std::to_string(o.min_corners_per_view) + " board corners; " + std::to_string(o.min_views) +
                  " are needed. Photograph the board (rig.json's charuco: " + std::to_string(rig->charuco.squares_x) + " x " +
                  std::to_string(rig->charuco.squares_y) + " squares, " + rig->charuco.dictionary + ") at several tilts, filling the frame");
  };
  detect(nullptr);
  enough_views();
  rig->camera.width = size.width, rig->camera.height = size.height;
  CameraMatrices m;
  std::vector<cv::Mat> rvecs, tvecs;
  const auto calibrate = [&] {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<std::vector<int>> ids;
    for (const auto& f : found) corners.push_back(f.points), ids.push_back(f.ids);
    return cv::aruco::calibrateCameraCharuco(corners, ids, board, size, m.K, m.D, rvecs, tvecs, cv::CALIB_FIX_K3);
  };
  calibrate();
  // Again on edges straightened with that first calibration (the distortion
  // bends an edge by up to ~0.05 px over the length the corner finder uses).
  {
    Camera first = rig->camera;
    first.fx = m.K.at<double>(0, 0), first.fy = m.K.at<double>(1, 1), first.cx = m.K.at<double>(0, 2), first.cy = m.K.at<double>(1, 2);
    first.k1 = m.D.at<double>(0), first.k2 = m.D.at<double>(1), first.p1 = m.D.at<double>(2), first.p2 = m.D.at<double>(3);
    first.k3 = m.D.total() > 4 ? m.D.at<double>(4) : 0;
    const UndistortedPixels straight(first);
    detect(&straight);
    enough_views();
  }
  calibrate();
  // A corner refined onto a marker's corner (steep views, small squares) lies
  // pixels off; it is dropped, and the views calibrated again.
  rep->corners_dropped = 0;
  for (size_t v = 0; v < found.size(); ++v) {
    std::vector<cv::Point3f> object;
    for (int id : found[v].ids) object.push_back(board->chessboardCorners[id]);
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object, rvecs[v], tvecs[v], m.K, m.D, projected);
    CharucoCorners kept;
    for (size_t i = 0; i < projected.size(); ++i) {
      if (cv::norm(projected[i] - found[v].points[i]) > o.corner_outlier_px) {
        ++rep->corners_dropped;
        continue;
      }
      kept.points.push_back(found[v].points[i]);
      kept.ids.push_back(found[v].ids[i]);
    }
    found[v] = std::move(kept);
  }
  found.erase(std::remove_if(found.begin(), found.end(),
                             [&](const CharucoCorners& f) { return f.points.size() < static_cast<size_t>(o.min_corners_per_view); }),
              found.end());
  if (static_cast<int>(found.size()) < o.min_views)
    throw Error((folder / "charuco").string() + ": only " + std::to_string(found.size()) + " ChArUco views keep >= " +
                std::to_string(o.min_corners_per_view) + " corners within calibrate.corner_outlier_px = " + Str(o.corner_outlier_px) +
                " px of the first fit; " + std::to_string(o.min_views) + " are needed. Photograph the board sharper and less steeply");
  rep->intrinsics_rms_px = calibrate();
  rep->views_used = static_cast<int>(found.size());
  rep->corners_used = 0;
  for (size_t v = 0; v < found.size(); ++v) {
    CharucoView view;
    for (size_t i = 0; i < found[v].points.size(); ++i) {
      const cv::Point3f& b = board->chessboardCorners[found[v].ids[i]];
      view.board.emplace_back(b.x, b.y, b.z);
      view.pixels.emplace_back(found[v].points[i].x, found[v].points[i].y);
    }
    view.camera_from_board = FromRvecTvec(rvecs[v], tvecs[v]);
    rep->corners_used += static_cast<int>(view.board.size());
    obs->views.push_back(std::move(view));
  }
  say("intrinsics from " + std::to_string(rep->views_used) + " views (" + std::to_string(rep->corners_used) + " corners, " +
      std::to_string(rep->corners_dropped) + " dropped), rms " + Str(rep->intrinsics_rms_px) + " px");
  const cv::Mat &K = m.K, &D = m.D;
  rig->camera.fx = K.at<double>(0, 0), rig->camera.fy = K.at<double>(1, 1);
  rig->camera.cx = K.at<double>(0, 2), rig->camera.cy = K.at<double>(1, 2);
  rig->camera.k1 = D.at<double>(0), rig->camera.k2 = D.at<double>(1), rig->camera.p1 = D.at<double>(2), rig->camera.p2 = D.at<double>(3);
  rig->camera.k3 = D.total() > 4 ? D.at<double>(4) : 0;
  return m;
}

// 2. Camera pose from the reference markers.
void CalibrateCameraPose(const std::filesystem::path& folder, const CameraMatrices& camera, const Say& say, Rig* rig,
                         CalibrationReport* rep, CalibrationObservations* obs) {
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
    const Eigen::Vector3d centre = 0.25 * (m.corners[0] + m.corners[1] + m.corners[2] + m.corners[3]);
    for (const EdgePoint& e : MarkerEdgePoints(marker_photo, corners[it->second]))
      obs->edges.push_back({m.corners[e.side], m.corners[(e.side + 1) % 4], e.along, centre, Eigen::Vector2d(e.pixel.x, e.pixel.y)});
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
  rep->edge_points = static_cast<int>(obs->edges.size());
  say("camera pose from " + std::to_string(rep->markers_found) + " markers, rms " + Str(rep->markers_rms_px) + " px (" +
      std::to_string(rep->edge_points) + " edge points for the refinement)");
}

// 3. Screen pose from the fringes seen in the flat mirror.
void CalibrateScreenPose(const std::filesystem::path& folder, const CalibrateOptions& o, const CameraMatrices& m, const Say& say,
                         Rig* rig, CalibrationReport* rep, CalibrationObservations* obs) {
  const cv::Mat &K = m.K, &D = m.D;
  const ResponseCurve response = FitResponse(folder / "reference", *rig, o.phase);
  const ScreenMap map = DecodeScreen(folder / "reference", *rig, rig->reference_fringes, response, o.phase);
  // A pixel whose footprint (blur included) reaches past the screen's edge
  // averages the fringes over the lit part only, so its phase is pulled
  // inwards: on the simulated rig that shrank the decoded screen by 0.09 %
  // (1.3 mm of screen distance). Pixels near an undecoded one are left out.
  cv::Mat inner = map.confidence > 0;
  if (o.screen_rim_px > 0)
    cv::erode(inner, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * o.screen_rim_px + 1, 2 * o.screen_rim_px + 1)));
  std::vector<cv::Point3f> screen_points;
  std::vector<cv::Point2f> pixels;
  for (int r = 0; r < map.x_px.rows; r += o.correspondence_step)
    for (int c = 0; c < map.x_px.cols; c += o.correspondence_step) {
      const double x = map.x_px.at<double>(r, c), y = map.y_px.at<double>(r, c);
      if (!std::isfinite(x) || !inner.at<std::uint8_t>(r, c)) continue;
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
  for (int i : inliers) {
    inlier_points.push_back(screen_points[i]), inlier_pixels.push_back(pixels[i]);
    // Back to the screen's own frame (x, y), for the refinement's reflection.
    obs->reflections.push_back({Eigen::Vector2d(pixels[i].x, pixels[i].y), Eigen::Vector2d(screen_points[i].x, -screen_points[i].y)});
  }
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

std::string CalibrationReportJson(const CalibrationReport& r) {
  const nlohmann::json j = {
      {"units", {{"rms", "px"}, {"time", "s"}}},
      {"charuco", {{"views", r.views_used}, {"corners", r.corners_used}, {"corners_dropped", r.corners_dropped}}},
      {"markers", {{"found", r.markers_found}, {"edge_points", r.edge_points}}},
      {"screen_points", r.screen_points},
      {"stepwise_rms_px", {{"charuco", r.intrinsics_rms_px}, {"marker_corners", r.markers_rms_px}, {"reflected_screen", r.screen_rms_px}}},
      {"refined_rms_px", {{"charuco", r.refined_charuco_rms_px}, {"marker_edges", r.refined_edge_rms_px}, {"reflected_screen", r.refined_screen_rms_px}}},
      {"marker_edge_offset_px", r.edge_offset_px},
      {"refine_iterations", r.refine_iterations},
      {"seconds", r.seconds}};
  return j.dump(2) + "\n";
}

Rig Calibrate(const std::filesystem::path& folder, const CalibrateOptions& o, CalibrationReport* report) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  const Say say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  Rig rig = LoadRig(folder / "rig.json");
  CalibrationReport local;
  CalibrationReport* rep = report ? report : &local;
  *rep = CalibrationReport{};
  CalibrationObservations obs;
  obs.mirror_z_mm = rig.reference.surface_z_mm;
  const CameraMatrices m = CalibrateIntrinsics(folder, o, say, &rig, rep, &obs);
  CalibrateCameraPose(folder, m, say, &rig, rep, &obs);
  rig.calibrated = true;  // the camera is, and the screen map needs only the camera size
  CalibrateScreenPose(folder, o, m, say, &rig, rep, &obs);
  rig.calibration_rms_px = rep->intrinsics_rms_px;
  if (o.refine) {
    const RefinementSummary r = RefineJointly(&obs, &rig.camera, &rig.screen);
    rep->refined_charuco_rms_px = r.charuco_rms_px;
    rep->refined_edge_rms_px = r.edge_rms_px;
    rep->refined_screen_rms_px = r.reflection_rms_px;
    rep->edge_offset_px = r.edge_offset_px;
    rep->refine_iterations = r.iterations;
    rig.calibration_rms_px = r.charuco_rms_px;
    say("joint refinement (" + std::to_string(r.iterations) + " iterations): rms ChArUco " + Str(r.charuco_rms_px) + " px, marker edges " +
        Str(r.edge_rms_px) + " px (offset " + Str(r.edge_offset_px) + " px), reflected screen " + Str(r.reflection_rms_px) + " px");
  }
  rig.source = "calibrated";
  rig.Check();
  rep->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rig;
}

}  // namespace anamorph::deflect
