#include "anamorph/studio/fringe_image.h"

#include "anamorph/mesh/image_file.h"

namespace anamorph::studio {

std::string FringeFramePng(const deflect::Frame& frame, const deflect::FringeSpec& fringes, const deflect::Screen& screen) {
  const std::vector<unsigned char> png = EncodePng(deflect::RenderFrame(frame, fringes, screen));
  return std::string(png.begin(), png.end());
}

}  // namespace anamorph::studio
