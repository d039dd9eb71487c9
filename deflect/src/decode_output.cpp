// What `anamorph deflect` writes: the corrected mirror, maps a person can look
// at (PNG, in urad and um, with a labelled colour bar) and summary.json.
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "anamorph/deflect/decode.h"
#include "anamorph/mesh/staging_dir.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/io.h"

namespace anamorph::deflect {
namespace {

// A map, +y up, scaled to [lo, hi] through the turbo colour map, grey where undefined.
cv::Mat RenderMap(const GridMap& g, const std::string& title, bool is_signed) {
  double extent = 0;
  std::vector<double> finite;
  for (double v : g.values)
    if (std::isfinite(v)) finite.push_back(std::abs(v));
  if (!finite.empty()) {
    std::nth_element(finite.begin(), finite.begin() + static_cast<long>(0.99 * (finite.size() - 1)), finite.end());
    extent = finite[static_cast<size_t>(0.99 * (finite.size() - 1))];
  }
  if (!(extent > 0)) extent = 1;
  const double lo = is_signed ? -extent : 0, hi = extent;
  const int scale = std::max(1, 600 / std::max(g.nx, g.ny));
  cv::Mat levels(g.ny, g.nx, CV_8UC1, cv::Scalar(0)), undefined(g.ny, g.nx, CV_8UC1, cv::Scalar(0));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double v = g.at(i, j);
      const int row = g.ny - 1 - j;
      if (!std::isfinite(v)) {
        undefined.at<std::uint8_t>(row, i) = 255;
        continue;
      }
      levels.at<std::uint8_t>(row, i) = cv::saturate_cast<std::uint8_t>(std::lround(255 * (v - lo) / (hi - lo)));
    }
  cv::Mat colour;
  cv::applyColorMap(levels, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(60, 60, 60), undefined);
  cv::resize(colour, colour, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const int bar_width = 110, header = 36;
  cv::Mat canvas(colour.rows + header, colour.cols + bar_width, CV_8UC3, cv::Scalar(255, 255, 255));
  colour.copyTo(canvas(cv::Rect(0, header, colour.cols, colour.rows)));
  cv::putText(canvas, title, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::Mat bar(colour.rows - 20, 1, CV_8UC1);
  for (int r = 0; r < bar.rows; ++r) bar.at<std::uint8_t>(r, 0) = cv::saturate_cast<std::uint8_t>(255 - 255 * r / std::max(1, bar.rows - 1));
  cv::Mat bar_colour;
  cv::applyColorMap(bar, bar_colour, cv::COLORMAP_TURBO);
  cv::resize(bar_colour, bar_colour, cv::Size(20, bar.rows), 0, 0, cv::INTER_NEAREST);
  const int bx = colour.cols + 12, by = header + 10;
  bar_colour.copyTo(canvas(cv::Rect(bx, by, 20, bar.rows)));
  for (int t = 0; t <= 4; ++t) {
    const double value = hi - (hi - lo) * t / 4;
    const int y = by + (bar.rows - 1) * t / 4;
    cv::putText(canvas, Fixed(value, std::abs(extent) < 10 ? 2 : 0), cv::Point(bx + 26, y + 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace

void WriteDecode(const std::filesystem::path& out, const DecodeResult& r, const Rig& rig) {
  StagingDir staging(out);
  const auto dir = staging.path();
  mesh::SaveMesh(dir / "mirror.ply", r.mirror);
  WritePng(dir / "slope_urad.png", RenderMap(r.slope_urad, "normal vs prior (urad)", false));
  WritePng(dir / "slope_x_urad.png", RenderMap(r.slope_x_urad, "slope x vs prior (urad)", true));
  WritePng(dir / "slope_y_urad.png", RenderMap(r.slope_y_urad, "slope y vs prior (urad)", true));
  WritePng(dir / "height_um.png", RenderMap(r.height_um, "height vs prior (um)", true));
  int measured = 0;
  for (bool m : r.measured) measured += m;
  const nlohmann::json summary = {
      {"units", {{"slope", "urad"}, {"height", "um"}, {"length", "mm"}}},
      {"rig_source", rig.source},
      {"slope_rms_urad", r.slope_rms_urad},
      {"height_rms_um", r.height_rms_um},
      {"height_pv_um", r.height_pv_um},
      {"coverage", r.coverage},
      {"vertices", r.mirror.NumVertices()},
      {"measured_vertices", measured},
      {"confidence", {{"median", r.confidence_median}, {"p10", r.confidence_p10}, {"meaning", "finest fringes' modulation / black-to-white swing"}}},
      {"decoded_pixels", r.valid_pixels},
      {"iterations", r.iterations},
      {"last_height_change_um", r.last_change_um},
      {"grid_mm", r.height_um.spacing},
      {"files", {"mirror.ply", "slope_urad.png", "slope_x_urad.png", "slope_y_urad.png", "height_um.png"}}};
  WriteTextAtomically(dir / "summary.json", summary.dump(2) + "\n");
  staging.Commit();
}

}  // namespace anamorph::deflect
