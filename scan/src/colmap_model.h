#pragma once
// COLMAP camera models known to the model reader (src/colmap_model.cpp).
#include <string>

namespace anamorph::scan {

// Parameters of a COLMAP camera model ("SIMPLE_RADIAL": 4), -1 if unknown.
int ColmapParamCount(const std::string& model);

}  // namespace anamorph::scan
