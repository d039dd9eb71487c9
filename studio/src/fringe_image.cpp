#include "anamorph/studio/fringe_image.h"

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>
#include <tbb/parallel_for.h>

#include "anamorph/mesh/image_file.h"

namespace anamorph::studio {

std::string FringeFramePng(const deflect::Frame& frame, const deflect::FringeSpec& fringes, const deflect::Screen& screen) {
  cv::Mat image(screen.height_px, screen.width_px, CV_8UC1);
  // A 4K frame is 8.3 M evaluations: rows in parallel keep it well under a second.
  tbb::parallel_for(0, image.rows, [&](int r) {
    auto* row = image.ptr<std::uint8_t>(r);
    for (int c = 0; c < image.cols; ++c)
      row[c] = cv::saturate_cast<std::uint8_t>(std::lround(deflect::CodeValue(frame, fringes, c + 0.5, r + 0.5)));
  });
  const std::vector<unsigned char> png = EncodePng(image);
  return std::string(png.begin(), png.end());
}

}  // namespace anamorph::studio
