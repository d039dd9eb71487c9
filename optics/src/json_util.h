#pragma once
// JSON pieces shared by the summaries of `sculpt` and `optimize`.
#include <nlohmann/json.hpp>

#include "anamorph/mesh/json_eigen.h"  // ToJson of points, for the summaries
#include "anamorph/optics/artifacts.h"

namespace anamorph::optics {

// {R, O, P, D, E, weights, tolerance_px, stretched_faces}
inline nlohmann::json ArtifactCountsJson(const ArtifactReport& a, const ArtifactOptions& options) {
  return {{"R", a.R}, {"O", a.O}, {"P", a.P}, {"D", a.D}, {"E", a.E},
          {"weights", {{"w0_reflection", options.w_reflection}, {"w1_occlusion", options.w_occlusion},
                       {"w2_path", options.w_path}, {"w3_disparity", options.w_disparity}}},
          {"tolerance_px", options.tolerance_px}, {"stretched_faces", a.stretched_faces}};
}

}  // namespace anamorph::optics
