#include "anamorph/press/run_plot.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/plot.hpp>

#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/error.h"

namespace anamorph::press {

namespace {

struct Series {
  std::vector<double> x, y;
  cv::Scalar color;
};

// Draws several series on shared axes: one cv::plot per series, same limits,
// combined on a white canvas.
cv::Mat Panel(const std::vector<Series>& series, const std::string& title, int width, int height) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]); x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]); y1 = std::max(y1, s.y[i]);
    }
  if (x0 > x1) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (x1 - x0 < 1e-9) x1 = x0 + 1.0;
  if (y1 - y0 < 1e-9) y1 = y0 + 1.0;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  bool first = true;
  for (const auto& s : series) {
    if (s.x.size() < 2) continue;
    cv::Mat xs(1, static_cast<int>(s.x.size()), CV_64F), ys(1, static_cast<int>(s.y.size()), CV_64F);
    for (size_t i = 0; i < s.x.size(); ++i) { xs.at<double>(0, static_cast<int>(i)) = s.x[i]; ys.at<double>(0, static_cast<int>(i)) = s.y[i]; }
    cv::Ptr<cv::plot::Plot2d> plot = cv::plot::Plot2d::create(xs, ys);
    plot->setMinX(x0); plot->setMaxX(x1); plot->setMinY(y0); plot->setMaxY(y1);
    plot->setPlotSize(width, height);
    plot->setPlotBackgroundColor(cv::Scalar(255, 255, 255));
    plot->setPlotLineColor(s.color);
    plot->setPlotAxisColor(cv::Scalar(120, 120, 120));
    plot->setPlotGridColor(cv::Scalar(225, 225, 225));
    plot->setPlotTextColor(cv::Scalar(60, 60, 60));
    plot->setShowGrid(first);
    plot->setShowText(false);
    plot->setNeedPlotLine(true);
    plot->setPlotLineWidth(2);
    cv::Mat img;
    plot->render(img);
    cv::flip(img, img, 0);  // Plot2d draws with y growing downwards
    if (img.size() != canvas.size()) cv::resize(img, img, canvas.size());
    cv::min(canvas, img, canvas);
    first = false;
  }
  auto label = [&](const std::string& text, cv::Point at) {
    cv::putText(canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.4g", v);
    return std::string(b);
  };
  cv::putText(canvas, title, cv::Point(60, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  label(num(y1), cv::Point(4, 36));
  label(num(y0), cv::Point(4, height - 22));
  label(num(x0), cv::Point(4, height - 6));
  label(num(x1), cv::Point(width - 60, height - 6));
  return canvas;
}

Series ModelCurve(const BulgeModel& m, double h_max, cv::Scalar color) {
  Series s;
  s.color = color;
  for (int i = 0; i <= 120; ++i) {
    const double h = h_max * i / 120.0;
    s.x.push_back(h);
    s.y.push_back(10.0 * m.LoadingPressureMpa(h));
  }
  return s;
}

}  // namespace

void WriteRunPlot(const std::filesystem::path& path, const std::vector<LogRow>& rows, const BulgeModel& prior,
                  const BulgeModel* fitted, double target) {
  Series p{{}, {}, cv::Scalar(200, 60, 20)}, h{{}, {}, cv::Scalar(20, 140, 20)}, ph{{}, {}, cv::Scalar(200, 60, 20)};
  double h_max = target;
  for (const auto& r : rows) {
    p.x.push_back(r.t_s); p.y.push_back(r.pressure_bar);
    h.x.push_back(r.t_s); h.y.push_back(r.height_mm);
    ph.x.push_back(r.height_mm); ph.y.push_back(r.pressure_bar);
    h_max = std::max(h_max, r.height_mm);
  }
  const int w = 900, hh = 300;
  std::vector<Series> curves = {ModelCurve(prior, h_max, cv::Scalar(150, 150, 150))};
  if (fitted) curves.push_back(ModelCurve(*fitted, h_max, cv::Scalar(20, 20, 200)));
  curves.push_back(ph);
  cv::Mat a = Panel({p}, "pressure [bar] vs time [s]", w, hh);
  cv::Mat b = Panel({h}, "dome height [mm] vs time [s]", w, hh);
  cv::Mat c = Panel(curves, "pressure [bar] vs height [mm]: run (blue), prior model (grey), refit (red)", w, hh);
  cv::Mat all;
  cv::vconcat(std::vector<cv::Mat>{a, b, c}, all);
  WritePng(path, all);
}

void WriteBulgePlot(const std::filesystem::path& path, const std::vector<double>& hs, const std::vector<double>& ps,
                    const std::vector<const BulgeModel*>& models) {
  Series data{hs, ps, cv::Scalar(200, 60, 20)};
  double h_max = 1.0;
  for (double v : hs) h_max = std::max(h_max, v);
  std::vector<Series> all;
  const cv::Scalar colors[] = {cv::Scalar(150, 150, 150), cv::Scalar(20, 20, 200), cv::Scalar(20, 140, 20)};
  for (size_t i = 0; i < models.size(); ++i) all.push_back(ModelCurve(*models[i], h_max, colors[i % 3]));
  all.push_back(data);
  WritePng(path, Panel(all, "pressure [bar] vs height [mm]: logs (blue), prior (grey), fitted (red)", 900, 450));
}

}  // namespace anamorph::press
