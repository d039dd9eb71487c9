#pragma once
// The images the screen shows: black, white, the phase-shifted fringes of
// every period in both screen directions, and uniform grey levels for the
// response curve. A fringe of period p px and step k shows, at screen
// position x px (pixel i spans [i, i + 1)),
//     code = 255 * (0.5 + 0.5 cos(2 pi x / p - 2 pi k / shifts)),
// so the phase 2 pi x / p encodes the position along the fringe direction.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "anamorph/deflect/rig.h"

namespace anamorph::deflect {

struct Frame {
  enum class Kind { kBlack, kWhite, kFringe, kGrey };
  Kind kind = Kind::kBlack;
  int direction = 0;     // fringes: 0 = phase along screen x (columns), 1 = along y (rows)
  int period_index = 0;  // fringes: index into FringeSpec::periods_px
  int shift = 0;         // fringes: step k
  int grey = 0;          // grey: code value
  std::string name;      // file stem, e.g. "fringe_x_p24_s3"
};

// black, white, then x then y fringes, coarse to fine, every step.
std::vector<Frame> MeasurementSequence(const FringeSpec& fringes);
// One uniform frame per rig grey level: "grey_000" ... "grey_255".
std::vector<Frame> GreySequence(const Rig& rig);

// The code value (0..255, not rounded) the frame asks for at screen position (x, y) px.
double CodeValue(const Frame& frame, const FringeSpec& fringes, double x_px, double y_px);

// The frames shown with one thing in front of the screen, in display order.
struct PatternSequence {
  std::string name;           // "measure" or "reference": also the photos' folder in RIG/
  std::string note;           // what must be in front of the screen while it is shown
  FringeSpec fringes;         // the spec its fringe frames belong to
  std::vector<Frame> frames;  // display order
};

// "measure" (the mirror under test: black, white, rig.fringes) then
// "reference" (the flat mirror: rig.reference_fringes, then the grey levels).
std::vector<PatternSequence> PatternSequences(const Rig& rig);

// The frame as the 8-bit image the screen shows, screen.height_px x
// screen.width_px: each pixel is CodeValue at its centre, rounded.
cv::Mat RenderFrame(const Frame& frame, const FringeSpec& fringes, const Screen& screen);

// Writes the frames as PNG into `folder`/measure (the mirror's sequence) and
// `folder`/reference (the flat mirror's coarser fringes and the grey levels),
// each with sequence.txt (display order); all or nothing.
void WritePatterns(const std::filesystem::path& folder, const Rig& rig);

}  // namespace anamorph::deflect
