#include "photo_features.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace anamorph::deflect {
namespace {

// Bilinear grey value at (x, y), pixel centres at integers; NaN outside.
double Bilinear(const cv::Mat& g, double x, double y) {
  if (!(x >= 0 && y >= 0 && x <= g.cols - 1.001 && y <= g.rows - 1.001)) return std::nan("");
  const int i = static_cast<int>(x), j = static_cast<int>(y);
  const double fx = x - i, fy = y - j;
  const auto at = [&](int r, int c) { return static_cast<double>(g.at<std::uint8_t>(r, c)); };
  return (1 - fy) * ((1 - fx) * at(j, i) + fx * at(j, i + 1)) + fy * ((1 - fx) * at(j + 1, i) + fx * at(j + 1, i + 1));
}

// The saddle where the chessboard's edges cross, from the image gradient
// along those edges only: every edge pixel's gradient g is normal to its
// edge, so the crossing q solves sum g g^T (q - p) = 0 (cornerSubPix's
// equations) over pixels p in a cross of four arms along the edges. The arms
// keep clear of the markers, whose borders run parallel to the edges
// `marker_gap` squares away (1/8 on the default board): a square window
// reaching them pulls a corner towards the nearer (larger) marker of a tilted
// board, which moved fx by -0.17 % on the simulated views, and one small
// enough to avoid them is noisy (0.07 px).
// Arms longer than 0.3 squares come near the markers where perspective
// narrows the gap (fx +0.03 %). Edge lines are unbiased under blur and a
// non-linear response: the gradient stays normal to a straight edge whatever
// its profile. `J`: px per board mm at the corner. Returns false where the
// arms would be too thin to be clear.
// Works in undistorted pixels when `u` is given (see UndistortedPixels): the
// edges are straight there, while over an arm the lens distortion bends them
// by up to ~0.05 px near the frame's corners. `corner` is in those coordinates.
bool RefineOnEdges(const cv::Mat& gx, const cv::Mat& gy, const UndistortedPixels* u, const Eigen::Matrix2d& J, double square_mm,
                   double marker_gap, Eigen::Vector2d* corner) {
  // Each arm's width is measured across it, in squares: a tilted board is
  // compressed in one direction only, and there its markers come closer. Blur
  // and the gradient filter spread an edge ~3 px.
  const double u_px = J.col(0).norm() * square_mm, v_px = J.col(1).norm() * square_mm;
  const double width_u = std::min(0.08, marker_gap - 3 / v_px), width_v = std::min(0.08, marker_gap - 3 / u_px), length = 0.3;  // squares
  if (width_u < 0.03 || width_v < 0.03) return false;
  const Eigen::Matrix2d to_squares = J.inverse() / square_mm;
  const int reach = static_cast<int>(std::ceil(length * square_mm * std::max(J.col(0).norm(), J.col(1).norm()))) + 1;
  const Eigen::Vector2d start = *corner;
  Eigen::Vector2d q = start;
  // The pixel nearest q (in the photo) is where the search box is centred.
  const auto photo_pixel = [&](const Eigen::Vector2d& ideal) { return u ? u->Distort(ideal) : ideal; };
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    const Eigen::Vector2d centre = photo_pixel(q);
    const int cx = static_cast<int>(std::lround(centre.x())), cy = static_cast<int>(std::lround(centre.y()));
    for (int y = cy - reach; y <= cy + reach; ++y)
      for (int x = cx - reach; x <= cx + reach; ++x) {
        if (x < 1 || y < 1 || x >= gx.cols - 1 || y >= gx.rows - 1) continue;
        const Eigen::Vector2d p = u ? u->At(x, y) : Eigen::Vector2d(x, y);
        const Eigen::Vector2d o = to_squares * (p - q);
        const bool along_u = std::abs(o.y()) < width_u && std::abs(o.x()) < length;
        const bool along_v = std::abs(o.x()) < width_v && std::abs(o.y()) < length;
        if (!along_u && !along_v) continue;
        // A gradient is a covector: undistorted, it is J^-T times the photo's.
        Eigen::Vector2d g(gx.at<float>(y, x), gy.at<float>(y, x));
        if (u) g = u->Jacobian(x, y).transpose().inverse() * g;
        const Eigen::Matrix2d G = g * g.transpose();
        A += G;
        b += G * p;
      }
    if (!(std::abs(A.determinant()) > 1e-9 * A.squaredNorm())) return false;
    const Eigen::Vector2d next = A.inverse() * b;
    if (!((next - start).norm() < 2.0)) return false;
    const double step = (next - q).norm();
    q = next;
    if (step < 1e-4) break;
  }
  *corner = q;
  return true;
}

}  // namespace

CharucoCorners DetectCharucoCorners(const cv::Mat& grey, const cv::Ptr<cv::aruco::CharucoBoard>& board, const UndistortedPixels* u) {
  CharucoCorners out;
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, board->dictionary, markers, ids);
  if (ids.empty()) return out;
  cv::Mat chess, chess_ids;
  cv::aruco::interpolateCornersCharuco(markers, ids, grey, board, chess, chess_ids);
  if (chess.total() < 4) return out;
  std::vector<cv::Point2f> approx, flat;
  std::vector<Eigen::Vector2d> ideal;  // approx, undistorted when u is given
  for (size_t k = 0; k < chess.total(); ++k) {
    // OpenCV 4.6's aruco refines ChArUco corners with pixel centres at +0.5
    // (measured: +0.49 px in x and y against the simulator's true corners);
    // calib3d's camera model, and this rig's, has them at integers. Left in,
    // that half pixel went into cx and cy.
    approx.push_back(chess.at<cv::Point2f>(static_cast<int>(k)) - cv::Point2f(0.5f, 0.5f));
    ideal.push_back(u ? u->Undistort(Eigen::Vector2d(approx.back().x, approx.back().y)) : Eigen::Vector2d(approx.back().x, approx.back().y));
    const int id = chess_ids.at<int>(static_cast<int>(k));
    out.ids.push_back(id);
    flat.emplace_back(board->chessboardCorners[id].x, board->chessboardCorners[id].y);
  }
  cv::Mat gx, gy;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  const double square = board->getSquareLength();
  const double marker_gap = (square - board->getMarkerLength()) / (2 * square);
  for (size_t k = 0; k < approx.size(); ++k) {
    // The board-to-image Jacobian from a homography of the neighbouring corners
    // (lens distortion bends the board over a few squares, not within one).
    std::vector<cv::Point2f> from, to;
    for (size_t m = 0; m < approx.size(); ++m)
      if (cv::norm(flat[m] - flat[k]) < 1.6 * square)
        from.push_back(flat[m]), to.emplace_back(static_cast<float>(ideal[m].x()), static_cast<float>(ideal[m].y()));
    cv::Point2f corner = approx[k];
    bool refined = false;
    if (from.size() >= 4) {
      const cv::Mat H = cv::findHomography(from, to, 0);
      if (!H.empty()) {
        auto map = [&](double x, double y) {
          const double w = H.at<double>(2, 0) * x + H.at<double>(2, 1) * y + H.at<double>(2, 2);
          return Eigen::Vector2d((H.at<double>(0, 0) * x + H.at<double>(0, 1) * y + H.at<double>(0, 2)) / w,
                                 (H.at<double>(1, 0) * x + H.at<double>(1, 1) * y + H.at<double>(1, 2)) / w);
        };
        const double h = 1;  // mm
        Eigen::Matrix2d J;
        J.col(0) = (map(flat[k].x + h, flat[k].y) - map(flat[k].x - h, flat[k].y)) / (2 * h);
        J.col(1) = (map(flat[k].x, flat[k].y + h) - map(flat[k].x, flat[k].y - h)) / (2 * h);
        Eigen::Vector2d q = ideal[k];
        refined = RefineOnEdges(gx, gy, u, J, square, marker_gap, &q);
        if (refined) {
          const Eigen::Vector2d photo = u ? u->Distort(q) : q;
          corner = cv::Point2f(static_cast<float>(photo.x()), static_cast<float>(photo.y()));
        }
      }
    }
    out.points.push_back(corner);
    out.refined += refined;
  }
  return out;
}

UndistortedPixels::UndistortedPixels(const Camera& camera) : camera_(camera) {
  camera_.world_from_camera = Eigen::Isometry3d::Identity();
  x_ = cv::Mat(camera.height, camera.width, CV_64F);
  y_ = cv::Mat(camera.height, camera.width, CV_64F);
  for (int r = 0; r < camera.height; ++r) {
    std::vector<Eigen::Vector2d> row;
    for (int c = 0; c < camera.width; ++c) row.emplace_back(c, r);
    const auto rays = camera_.Rays(row);
    for (int c = 0; c < camera.width; ++c) {
      x_.at<double>(r, c) = camera.fx * rays[c].x() / rays[c].z() + camera.cx;
      y_.at<double>(r, c) = camera.fy * rays[c].y() / rays[c].z() + camera.cy;
    }
  }
}

Eigen::Vector2d UndistortedPixels::At(int x, int y) const { return {x_.at<double>(y, x), y_.at<double>(y, x)}; }

Eigen::Matrix2d UndistortedPixels::Jacobian(int x, int y) const {
  const int x0 = std::max(0, x - 1), x1 = std::min(x_.cols - 1, x + 1), y0 = std::max(0, y - 1), y1 = std::min(x_.rows - 1, y + 1);
  Eigen::Matrix2d J;
  J.col(0) = (At(x1, y) - At(x0, y)) / (x1 - x0);
  J.col(1) = (At(x, y1) - At(x, y0)) / (y1 - y0);
  return J;
}

Eigen::Vector2d UndistortedPixels::Undistort(const Eigen::Vector2d& photo) const {
  const Eigen::Vector3d ray = camera_.Ray(photo.x(), photo.y());
  return {camera_.fx * ray.x() / ray.z() + camera_.cx, camera_.fy * ray.y() / ray.z() + camera_.cy};
}

Eigen::Vector2d UndistortedPixels::Distort(const Eigen::Vector2d& ideal) const {
  const Eigen::Vector3d p((ideal.x() - camera_.cx) / camera_.fx, (ideal.y() - camera_.cy) / camera_.fy, 1);
  return *camera_.Project(p);
}

std::vector<EdgePoint> MarkerEdgePoints(const cv::Mat& grey, const std::vector<cv::Point2f>& corners) {
  std::vector<EdgePoint> points;
  const cv::Point2d centre = 0.25 * (cv::Point2d(corners[0]) + cv::Point2d(corners[1]) + cv::Point2d(corners[2]) + cv::Point2d(corners[3]));
  for (int side = 0; side < 4; ++side) {
    const cv::Point2d a = corners[side], b = corners[(side + 1) % 4];
    const double length = cv::norm(b - a);
    if (length < 8) continue;
    const cv::Point2d t = (b - a) / length;
    cv::Point2d n(-t.y, t.x);
    if (n.dot(0.5 * (a + b) - centre) < 0) n = -n;  // outwards, towards the paper
    // Search +-3 px across the edge: the border is one cell (1/7 of the marker) thick.
    const double reach = std::min(3.0, length / 7 * 0.6);
    const int steps = static_cast<int>(std::floor(0.7 * length));
    for (int k = 0; k <= steps; ++k) {
      const double along = 0.15 + 0.7 * k / std::max(1, steps);
      const cv::Point2d m = a + along * length * t;
      std::vector<double> profile;
      const double dt = 0.1;
      for (double s = -reach; s <= reach + 1e-9; s += dt) profile.push_back(Bilinear(grey, m.x + s * n.x, m.y + s * n.y));
      if (std::any_of(profile.begin(), profile.end(), [](double v) { return std::isnan(v); })) continue;
      const int ends = std::max(2, static_cast<int>(profile.size() / 6));
      double dark = 0, bright = 0;
      for (int i = 0; i < ends; ++i) dark += profile[i], bright += profile[profile.size() - 1 - i];
      dark /= ends, bright /= ends;
      if (bright - dark < 20) continue;  // no clear step (a bit, glare, out of focus)
      const double level = 0.5 * (dark + bright);
      // The crossing nearest the approximate edge.
      double best = 1e9;
      for (size_t i = 0; i + 1 < profile.size(); ++i) {
        if ((profile[i] - level) * (profile[i + 1] - level) > 0 || profile[i] == profile[i + 1]) continue;
        const double s = -reach + dt * (i + (level - profile[i]) / (profile[i + 1] - profile[i]));
        if (std::abs(s) < std::abs(best)) best = s;
      }
      if (std::abs(best) > reach - 0.5) continue;
      points.push_back({side, along, m + best * n});
    }
  }
  return points;
}

}  // namespace anamorph::deflect
