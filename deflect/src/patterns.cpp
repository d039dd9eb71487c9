#include "anamorph/deflect/patterns.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "anamorph/mesh/staging_dir.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {

std::vector<Frame> MeasurementSequence(const FringeSpec& fringes) {
  std::vector<Frame> frames;
  frames.push_back({Frame::Kind::kBlack, 0, 0, 0, 0, "black"});
  frames.push_back({Frame::Kind::kWhite, 0, 0, 0, 255, "white"});
  for (int d = 0; d < 2; ++d)
    for (int p = 0; p < static_cast<int>(fringes.periods_px.size()); ++p)
      for (int k = 0; k < fringes.shifts; ++k) {
        char name[96];
        std::snprintf(name, sizeof name, "fringe_%c_p%g_s%d", d == 0 ? 'x' : 'y', fringes.periods_px[p], k);
        frames.push_back({Frame::Kind::kFringe, d, p, k, 0, name});
      }
  return frames;
}

std::vector<Frame> GreySequence(const Rig& rig) {
  std::vector<Frame> frames;
  for (int g : rig.grey_levels) {
    char name[32];
    std::snprintf(name, sizeof name, "grey_%03d", g);
    frames.push_back({Frame::Kind::kGrey, 0, 0, 0, g, name});
  }
  return frames;
}

double CodeValue(const Frame& frame, const FringeSpec& fringes, double x_px, double y_px) {
  switch (frame.kind) {
    case Frame::Kind::kBlack: return 0;
    case Frame::Kind::kWhite: return 255;
    case Frame::Kind::kGrey: return frame.grey;
    case Frame::Kind::kFringe: break;
  }
  const double position = frame.direction == 0 ? x_px : y_px;
  const double phase = 2 * std::numbers::pi * position / fringes.periods_px[frame.period_index] -
                       2 * std::numbers::pi * frame.shift / fringes.shifts;
  return 255 * (0.5 + 0.5 * std::cos(phase));
}

namespace {

// The frame as the 8-bit image the screen displays.
cv::Mat RenderFrame(const Frame& frame, const Rig& rig) {
  cv::Mat image(rig.screen.height_px, rig.screen.width_px, CV_8UC1);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      image.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(std::lround(CodeValue(frame, rig.fringes, c + 0.5, r + 0.5)));
  return image;
}

}  // namespace

void WritePatterns(const std::filesystem::path& folder, const Rig& rig) {
  rig.Check();
  StagingDir staging(folder);
  auto write = [&](const std::filesystem::path& sub, std::vector<Frame> frames, const FringeSpec& fringes, const std::string& note) {
    std::filesystem::create_directories(staging.path() / sub);
    std::ofstream order(staging.path() / sub / "sequence.txt");
    order << "# " << note << "\n# Show these full-screen, pixel for pixel (no scaling), in this order; photograph each.\n";
    Rig shown = rig;
    shown.fringes = fringes;
    for (const Frame& f : frames) {
      const auto file = staging.path() / sub / (f.name + ".png");
      WritePng(file, RenderFrame(f, shown));
      order << f.name << ".png\n";
    }
  };
  write("measure", MeasurementSequence(rig.fringes), rig.fringes, "With the mirror under test in place: photos go to RIG/measure/.");
  auto reference = MeasurementSequence(rig.reference_fringes);
  const auto greys = GreySequence(rig);
  reference.insert(reference.end(), greys.begin(), greys.end());
  write("reference", reference, rig.reference_fringes,
        "With the flat reference mirror in place: photos go to RIG/reference/ (plus markers.png, screen black, room light on).");
  staging.Commit();
}

}  // namespace anamorph::deflect
