#include "stale_warnings.h"

#include <algorithm>

#include "anamorph/piece/status.h"

namespace anamorph::piece::internal {

std::vector<std::string> StaleUpstreamWarnings(const PieceLayout& piece, const std::string& step) {
  std::vector<std::string> warnings;
  const std::vector<std::string>& upstream = Upstream(step);
  for (const StepStatus& s : PieceStatus(piece)) {
    if (s.state != StepState::kStale || std::find(upstream.begin(), upstream.end(), s.step) == upstream.end()) continue;
    warnings.push_back(s.step + " is stale (" + s.reasons.front() + "); run `anamorph " + s.step + " " +
                       piece.root().string() + "` first for " + step + " to use its new results");
  }
  return warnings;
}

}  // namespace anamorph::piece::internal
