#pragma once
// ArUco markers in a photo with corners refined on the marker edges
// (src/marker_corners.cpp; needs OpenCV's headers).
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace anamorph::scan {

struct MarkerSighting {
  int id = 0;
  // Corners of the square through the middle of the black border (the
  // outer square shrunk by one cell: side_fraction of the marker side), in
  // ArUco's corner order, COLMAP pixel convention (the top-left pixel's
  // centre is (0.5, 0.5)).
  std::array<Eigen::Vector2d, 4> corners;
};

// Shortest over longest side of the corners' square: 1 seen square on,
// about the sine of the elevation seen from the side.
double Squareness(const MarkerSighting& marker);

struct MarkerImage {
  std::vector<MarkerSighting> markers;  // only markers whose four midlines were measured
  double side_fraction = 1;             // midline side / marker side: (cells - 1) / cells
  int rejected = 0;                     // detected, but not measured (no white bit along a side, too little contrast)
};

// Cells across a marker of the dictionary, border included (4X4_50: 6).
// Throws anamorph::Error naming photos.dictionary for an unknown one.
int MarkerCells(const std::string& dictionary);

// Whether every side of marker `id`'s border has a white bit inside it,
// which FindMarkers needs to measure that side's midline (4X4_50: 36 of the
// 50 ids; not 1, 12, 16, 17, 26, 28, 30, 34, 35, 37, 38, 41, 44, 49).
bool MarkerMeasurable(const std::string& dictionary, int id);

// Detects the markers (OpenCV aruco), then measures the midline of each side
// of the black border as the line through the centres of its profiles where
// a white bit lies inside it, and intersects the four lines. Unlike an edge,
// that midline does not move with the blur or the tone curve (sRGB, linear or
// any other monotone one). Markers that are not MarkerMeasurable are
// counted in `rejected`.
MarkerImage FindMarkers(const cv::Mat& grey, const std::string& dictionary);

}  // namespace anamorph::scan
