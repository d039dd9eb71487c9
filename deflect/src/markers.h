#pragma once
// ArUco dictionaries by name and the ChArUco board of a rig (OpenCV aruco).
#include <opencv2/aruco/charuco.hpp>
#include <string>

#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

// "DICT_4X4_50" ... "DICT_7X7_1000", "DICT_ARUCO_ORIGINAL"; throws anamorph::Error naming `field` otherwise.
cv::Ptr<cv::aruco::Dictionary> Dictionary(const std::string& name, const std::string& field);

cv::Ptr<cv::aruco::CharucoBoard> Board(const CharucoSpec& spec);

}  // namespace anamorph::deflect
