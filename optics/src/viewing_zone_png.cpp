#include "anamorph/optics/viewing_zone_png.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "anamorph/mesh/image_file.h"

namespace anamorph::optics {
namespace {

constexpr int kCell = 44, kMargin = 16, kGap = 24, kTitle = 28, kPanelHeader = 22, kAxisLabel = 20, kLegend = 44;
constexpr int kMinWidth = 560;  // room for the title and the legend

// error.png's scale: green 0 px, yellow 1 px, red >= 3 px (BGR).
cv::Scalar ErrorColour(double e) {
  e = std::clamp(e, 0.0, 3.0);
  const double red = std::min(1.0, e), green = e <= 1 ? 1.0 : std::max(0.0, 1 - (e - 1) / 2);
  return cv::Scalar(0, 255 * green, 255 * red);
}

const cv::Scalar kNoData(150, 150, 150), kInk(20, 20, 20);

void Text(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.42) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
}

}  // namespace

Eigen::Vector2i ViewingZonePngSize(const Eigen::Vector3i& points) {
  const int panels = points.z() * points.x() * kCell + (points.z() - 1) * kGap;
  return {std::max(kMinWidth, 2 * kMargin + panels),
          2 * kMargin + kTitle + kPanelHeader + points.y() * kCell + kAxisLabel + kLegend};
}

void WriteViewingZonePng(const std::filesystem::path& path, const ViewingZone& zone) {
  const Eigen::Vector3i n = zone.grid.points;
  const Eigen::Vector2i size = ViewingZonePngSize(n);
  cv::Mat image(size.y(), size.x(), CV_8UC3, cv::Scalar(250, 250, 250));
  char text[200];
  std::snprintf(text, sizeof text, "viewing zone: median error per eye position (px at %dx%d)", zone.width, zone.height);
  Text(image, text, {kMargin, kMargin + 16}, 0.5);
  const int top = kMargin + kTitle + kPanelHeader;
  for (int k = 0; k < n.z(); ++k) {
    const int left = kMargin + k * (n.x() * kCell + kGap);
    std::snprintf(text, sizeof text, "depth %+.0f mm", zone.grid.Offset(0, 0, k).z());
    Text(image, text, {left, top - 7});
    for (int j = 0; j < n.y(); ++j) {
      for (int i = 0; i < n.x(); ++i) {
        const ZonePoint& p = zone.At(i, j, k);
        const cv::Rect cell(left + i * kCell, top + (n.y() - 1 - j) * kCell, kCell, kCell);  // up is up
        const bool data = p.inside.empty() && p.both_pixels > 0;
        cv::rectangle(image, cell, data ? ErrorColour(p.error_px_median) : kNoData, cv::FILLED);
        cv::rectangle(image, cell, cv::Scalar(255, 255, 255), 1);
        if (data) {
          std::snprintf(text, sizeof text, p.error_px_median < 10 ? "%.2f" : "%.0f", p.error_px_median);
          Text(image, text, {cell.x + 5, cell.y + kCell / 2 + 4}, 0.36);
        }
      }
    }
    if (k == n.z() / 2) {  // the design eye
      const cv::Rect centre(left + (n.x() / 2) * kCell, top + (n.y() / 2) * kCell, kCell, kCell);
      cv::rectangle(image, centre, cv::Scalar(0, 0, 0), 2);
    }
    std::snprintf(text, sizeof text, "right %+.0f..%+.0f mm", zone.grid.Offset(0, 0, 0).x(), zone.grid.Offset(n.x() - 1, 0, 0).x());
    Text(image, text, {left, top + n.y() * kCell + 14}, 0.36);
  }
  // Legend: the colour scale as pixels, then the grey and the outline.
  const int y0 = top + n.y() * kCell + kAxisLabel + 6, bar = 180;
  for (int x = 0; x < bar; ++x) {
    cv::line(image, {kMargin + x, y0}, {kMargin + x, y0 + 12}, ErrorColour(3.0 * x / (bar - 1)));
  }
  for (int tick = 0; tick <= 3; ++tick) {
    const int x = kMargin + tick * (bar - 1) / 3;
    cv::line(image, {x, y0 + 12}, {x, y0 + 16}, kInk);
    Text(image, tick == 3 ? ">=3 px" : std::to_string(tick), {x - 3, y0 + 30}, 0.36);
  }
  const int x1 = kMargin + bar + 64;
  cv::rectangle(image, cv::Rect(x1, y0, 14, 14), kNoData, cv::FILLED);
  Text(image, "nothing to compare", {x1 + 20, y0 + 12}, 0.36);
  cv::rectangle(image, cv::Rect(x1 + 160, y0, 14, 14), cv::Scalar(0, 0, 0), 2);
  Text(image, "design eye", {x1 + 180, y0 + 12}, 0.36);
  std::snprintf(text, sizeof text, "vertical %+.0f..%+.0f mm (up is up)", zone.grid.Offset(0, 0, 0).y(),
                zone.grid.Offset(0, n.y() - 1, 0).y());
  Text(image, text, {x1, y0 + 30}, 0.36);
  WritePng(path, image);
}

}  // namespace anamorph::optics
