#pragma once
// Internal header (OpenCV types). What the calibration measures in its photos,
// in calib3d's pixel convention (pixel centres at integer coordinates, as
// Camera::Project and Camera::Ray):
//  - ChArUco corners: where the chessboard's edges cross, unbiased under blur
//    and a non-linear camera response;
//  - points on the outer edges of printed ArUco markers: where the photo
//    crosses half-way between the black border and the white paper. Blur and
//    the response move such a crossing by the same amount on every edge with
//    black on the inside, which the refinement estimates (an edge offset),
//    while a corner of a blurred square is pulled inwards by more.
#include <Eigen/Core>
#include <opencv2/aruco/charuco.hpp>
#include <vector>

#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

// Where each photo pixel would be without the lens distortion (px, the same
// fx, fy, cx, cy), for finding corners on straight edges.
class UndistortedPixels {
 public:
  explicit UndistortedPixels(const Camera& camera);
  Eigen::Vector2d At(int x, int y) const;
  Eigen::Matrix2d Jacobian(int x, int y) const;  // d(undistorted) / d(photo pixel)
  Eigen::Vector2d Undistort(const Eigen::Vector2d& photo) const;
  Eigen::Vector2d Distort(const Eigen::Vector2d& ideal) const;

 private:
  Camera camera_;
  cv::Mat x_, y_;  // CV_64F
};

struct CharucoCorners {
  std::vector<cv::Point2f> points;  // px
  std::vector<int> ids;             // into board->chessboardCorners
  int refined = 0;                  // corners refined on the board's edges (the others: OpenCV's)
};

// Detects the board's markers and ChArUco corners (OpenCV aruco), then refines
// every corner on the chessboard edges that cross there, clear of the markers.
// With `u` (a first calibration of the camera) the edges are taken straight in
// undistorted pixels; without, in the photo's.
CharucoCorners DetectCharucoCorners(const cv::Mat& grey, const cv::Ptr<cv::aruco::CharucoBoard>& board,
                                    const UndistortedPixels* u = nullptr);

// A point on side `side` (from corner side to corner side + 1, OpenCV order)
// of a marker's outer black square, at fraction `along` of the side.
struct EdgePoint {
  int side = 0;
  double along = 0;
  cv::Point2d pixel;
};

// Edge points along the middle 70 % of each side of a marker detected with
// approximate `corners` (4, OpenCV order), one per pixel of side length.
// Samples whose profile is not a clean dark-to-bright step are skipped.
std::vector<EdgePoint> MarkerEdgePoints(const cv::Mat& grey, const std::vector<cv::Point2f>& corners);

}  // namespace anamorph::deflect
