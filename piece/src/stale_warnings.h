#pragma once
// Warnings about stale steps a step builds on, shown before it runs.
#include <string>
#include <vector>

#include "anamorph/piece/layout.h"

namespace anamorph::piece::internal {

std::vector<std::string> StaleUpstreamWarnings(const PieceLayout& piece, const std::string& step);

}  // namespace anamorph::piece::internal
