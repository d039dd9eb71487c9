#pragma once
// What a step of the workshop loop says while it runs (stale steps it builds
// on, the module's own progress lines).
#include <functional>
#include <string>

namespace anamorph::piece {

using StepProgress = std::function<void(const std::string&)>;

}  // namespace anamorph::piece
