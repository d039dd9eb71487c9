#include "anamorph/deflect/patterns.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include <opencv2/core.hpp>
#include <tbb/parallel_for.h>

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

cv::Mat RenderFrame(const Frame& frame, const FringeSpec& fringes, const Screen& screen) {
  cv::Mat image(screen.height_px, screen.width_px, CV_8UC1);
  // A 4K frame is 8.3 M evaluations: rows in parallel keep it well under a second.
  tbb::parallel_for(0, image.rows, [&](int r) {
    auto* row = image.ptr<std::uint8_t>(r);
    for (int c = 0; c < image.cols; ++c)
      row[c] = cv::saturate_cast<std::uint8_t>(std::lround(CodeValue(frame, fringes, c + 0.5, r + 0.5)));
  });
  return image;
}

std::vector<PatternSequence> PatternSequences(const Rig& rig) {
  PatternSequence measure{"measure", "With the mirror under test in place, room dark: photos go to RIG/measure/.", rig.fringes,
                          MeasurementSequence(rig.fringes)};
  PatternSequence reference{"reference",
                            "With the flat reference mirror in place, room dark: photos go to RIG/reference/ (plus "
                            "markers.png first, screen black, room light on).",
                            rig.reference_fringes, MeasurementSequence(rig.reference_fringes)};
  const std::vector<Frame> greys = GreySequence(rig);
  reference.frames.insert(reference.frames.end(), greys.begin(), greys.end());
  return {measure, reference};
}

void WritePatterns(const std::filesystem::path& folder, const Rig& rig) {
  rig.Check();
  StagingDir staging(folder);
  for (const PatternSequence& sequence : PatternSequences(rig)) {
    const std::filesystem::path dir = staging.path() / sequence.name;
    std::filesystem::create_directories(dir);
    std::ofstream order(dir / "sequence.txt");
    order << "# " << sequence.note << "\n# Show these full-screen, pixel for pixel (no scaling), in this order; photograph each.\n";
    for (const Frame& f : sequence.frames) {
      WritePng(dir / (f.name + ".png"), RenderFrame(f, sequence.fringes, rig.screen));
      order << f.name << ".png\n";
    }
  }
  staging.Commit();
}

}  // namespace anamorph::deflect
