#pragma once
// Internal header (OpenCV types). From photos of the fringe sequence to the screen point every camera pixel
// sees: linearise with the response curve, N-step phase per period, then
// temporal (multi-frequency) unwrapping from the coarsest, absolute period to
// the finest. Confidence is the finest fringes' modulation as a fraction of
// the full black-to-white swing.
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "anamorph/deflect/phase_options.h"
#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

// Code value (0..255) the screen showed, from a pixel's photo normalised
// between its black and white photos; measured from the grey-level photos.
struct ResponseCurve {
  std::vector<double> code;        // the grey levels
  std::vector<double> normalised;  // median (I - I_black) / (I_white - I_black) per level, increasing
  double ToCode(double normalised_value) const;
};


struct ScreenMap {
  cv::Mat x_px, y_px;   // CV_64F screen position per camera pixel; NaN where invalid
  cv::Mat confidence;   // CV_32F, 0..1 (0 where invalid)
  int valid = 0;        // decoded pixels
};

// Loads `folder`/<frame>.png for every frame of the measurement sequence.
// Throws anamorph::Error (naming the folder and file) on missing or extra
// fringe photos, a wrong image size, saturation, or no modulation.
std::vector<cv::Mat> LoadSequence(const std::filesystem::path& folder, const Rig& rig, const FringeSpec& fringes);

ResponseCurve FitResponse(const std::filesystem::path& folder, const Rig& rig, const PhaseOptions& options);

// `fringes`: the rig's fringes (the mirror) or reference_fringes (the flat mirror).
ScreenMap DecodeScreen(const std::filesystem::path& folder, const Rig& rig, const FringeSpec& fringes, const ResponseCurve& response,
                       const PhaseOptions& options);

}  // namespace anamorph::deflect
