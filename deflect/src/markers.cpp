#include "markers.h"

#include <map>
#include <numeric>

#include "anamorph/mesh/error.h"

namespace anamorph::deflect {

cv::Ptr<cv::aruco::Dictionary> Dictionary(const std::string& name, const std::string& field) {
  using namespace cv::aruco;
  static const std::map<std::string, PREDEFINED_DICTIONARY_NAME> names = {
      {"DICT_4X4_50", DICT_4X4_50},     {"DICT_4X4_100", DICT_4X4_100},   {"DICT_4X4_250", DICT_4X4_250},
      {"DICT_4X4_1000", DICT_4X4_1000}, {"DICT_5X5_50", DICT_5X5_50},     {"DICT_5X5_100", DICT_5X5_100},
      {"DICT_5X5_250", DICT_5X5_250},   {"DICT_5X5_1000", DICT_5X5_1000}, {"DICT_6X6_50", DICT_6X6_50},
      {"DICT_6X6_100", DICT_6X6_100},   {"DICT_6X6_250", DICT_6X6_250},   {"DICT_6X6_1000", DICT_6X6_1000},
      {"DICT_7X7_50", DICT_7X7_50},     {"DICT_7X7_100", DICT_7X7_100},   {"DICT_7X7_250", DICT_7X7_250},
      {"DICT_7X7_1000", DICT_7X7_1000}, {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL}};
  const auto it = names.find(name);
  if (it == names.end()) throw Error(field + " = \"" + name + "\": unknown ArUco dictionary; use one of DICT_4X4_50 ... DICT_7X7_1000");
  return getPredefinedDictionary(it->second);
}

cv::Ptr<cv::aruco::CharucoBoard> Board(const CharucoSpec& spec) {
  spec.Check();
  const cv::Ptr<cv::aruco::Dictionary> source = Dictionary(spec.dictionary, "charuco.dictionary");
  const int markers = spec.squares_x * spec.squares_y / 2;
  if (spec.first_id < 0 || spec.first_id + markers > source->bytesList.rows)
    throw Error("charuco.first_id = " + std::to_string(spec.first_id) + ": the board's " + std::to_string(markers) +
                " markers must fit in " + spec.dictionary + " (" + std::to_string(source->bytesList.rows) + " ids)");
  cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
      spec.squares_x, spec.squares_y, static_cast<float>(spec.square_mm), static_cast<float>(spec.marker_mm), source);
  std::iota(board->ids.begin(), board->ids.end(), spec.first_id);
  return board;
}

}  // namespace anamorph::deflect
