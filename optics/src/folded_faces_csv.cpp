#include <algorithm>

#include "anamorph/optics/folds.h"

namespace anamorph::optics {

std::string FoldedFacesCsv(const FoldReport& folds) {
  // A crossing folds both faces, whichever edge crossed: pairs both ways
  // round, once each, grouped by their first face.
  std::vector<std::pair<int, int>> meets;
  meets.reserve(2 * folds.crossings.size());
  for (const auto& [f, g] : folds.crossings) {
    meets.emplace_back(f, g);
    meets.emplace_back(g, f);
  }
  std::sort(meets.begin(), meets.end());
  meets.erase(std::unique(meets.begin(), meets.end()), meets.end());
  std::string csv = "face,other_face,other_faces\n";
  for (size_t i = 0; i < meets.size();) {
    size_t j = i;
    while (j < meets.size() && meets[j].first == meets[i].first) ++j;
    csv += std::to_string(meets[i].first) + "," + std::to_string(meets[i].second) + "," + std::to_string(j - i) + "\n";
    i = j;
  }
  return csv;
}

}  // namespace anamorph::optics
