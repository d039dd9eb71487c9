#include "phase.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "anamorph/deflect/patterns.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

cv::Mat LoadPhoto(const std::filesystem::path& file, const Camera& camera) {
  if (!std::filesystem::exists(file)) throw Error(file.string() + ": missing photo");
  cv::Mat image = ReadGreyImage(file);
  if (image.cols != camera.width || image.rows != camera.height)
    throw Error(file.string() + ": " + std::to_string(image.cols) + " x " + std::to_string(image.rows) + " px, but rig.json's camera is " +
                std::to_string(camera.width) + " x " + std::to_string(camera.height) + " px; fix camera.width_px/height_px or the photo");
  return image;
}

}  // namespace

void PhaseOptions::Check() const {
  if (!(min_modulation > 0 && min_modulation < 1)) throw Error("phase.min_modulation = " + Str(min_modulation) + ": must be in (0, 1)");
  if (!(min_swing_dn > 0)) throw Error("phase.min_swing_dn = " + Str(min_swing_dn) + ": must be > 0");
  if (!(max_saturated >= 0 && max_saturated < 1)) throw Error("phase.max_saturated = " + Str(max_saturated) + ": must be in [0, 1)");
  if (!(max_unwrap_residual > 0 && max_unwrap_residual < 0.5)) throw Error("phase.max_unwrap_residual = " + Str(max_unwrap_residual) + ": must be in (0, 0.5)");
}

double ResponseCurve::ToCode(double n) const {
  if (n <= normalised.front()) return code.front();
  if (n >= normalised.back()) return code.back();
  const auto it = std::upper_bound(normalised.begin(), normalised.end(), n);
  const size_t i = static_cast<size_t>(it - normalised.begin());
  const double f = (n - normalised[i - 1]) / (normalised[i] - normalised[i - 1]);
  return code[i - 1] + f * (code[i] - code[i - 1]);
}

std::vector<cv::Mat> LoadSequence(const std::filesystem::path& folder, const Rig& rig, const FringeSpec& fringes) {
  if (!std::filesystem::is_directory(folder)) throw Error(folder.string() + ": no such folder of photos");
  const auto frames = MeasurementSequence(fringes);
  std::set<std::string> expected;
  std::vector<std::string> missing;
  for (const Frame& f : frames) {
    expected.insert(f.name + ".png");
    if (!std::filesystem::exists(folder / (f.name + ".png"))) missing.push_back(f.name + ".png");
  }
  std::vector<std::string> extra;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fringe_", 0) == 0 && !expected.count(name)) extra.push_back(name);
  }
  if (!missing.empty() || !extra.empty()) {
    std::string message = folder.string() + ": wrong number of photos: rig.json's fringes (" + std::to_string(fringes.periods_px.size()) +
                          " periods x " + std::to_string(fringes.shifts) + " steps x 2 directions, plus black and white) need " +
                          std::to_string(frames.size());
    if (!missing.empty()) message += "; missing " + std::to_string(missing.size()) + " (first: " + missing.front() + ")";
    if (!extra.empty()) message += "; " + std::to_string(extra.size()) + " not in the sequence (first: " + extra.front() + ")";
    throw Error(message + ". Photograph exactly the patterns `anamorph deflect patterns` writes for this rig.");
  }
  std::vector<cv::Mat> photos;
  for (const Frame& f : frames) photos.push_back(LoadPhoto(folder / (f.name + ".png"), rig.camera));
  return photos;
}

ResponseCurve FitResponse(const std::filesystem::path& folder, const Rig& rig, const PhaseOptions& options) {
  options.Check();
  std::vector<cv::Mat> greys;
  for (const Frame& f : GreySequence(rig)) greys.push_back(LoadPhoto(folder / (f.name + ".png"), rig.camera));
  const cv::Mat& black = greys.front();
  const cv::Mat& white = greys.back();
  ResponseCurve curve;
  for (size_t g = 0; g < greys.size(); ++g) {
    std::vector<double> values;
    for (int r = 0; r < black.rows; ++r)
      for (int c = 0; c < black.cols; ++c) {
        const double swing = white.at<std::uint8_t>(r, c) - black.at<std::uint8_t>(r, c);
        if (swing < options.min_swing_dn || white.at<std::uint8_t>(r, c) >= 255) continue;
        values.push_back((greys[g].at<std::uint8_t>(r, c) - black.at<std::uint8_t>(r, c)) / swing);
      }
    if (values.size() < 100)
      throw Error(folder.string() + ": the grey-level photos show (almost) no screen (" + std::to_string(values.size()) +
                  " pixels brighter in white than in black by " + Str(options.min_swing_dn) + " DN); is the screen on and seen in the mirror?");
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    curve.code.push_back(rig.grey_levels[g]);
    curve.normalised.push_back(values[values.size() / 2]);
  }
  curve.normalised.front() = 0, curve.normalised.back() = 1;
  for (size_t i = 1; i < curve.normalised.size(); ++i)
    if (!(curve.normalised[i] > curve.normalised[i - 1]))
      throw Error(folder.string() + ": the camera's response does not increase between grey levels " + Str(curve.code[i - 1]) + " and " +
                  Str(curve.code[i]) + " (saturated or clipped); lower the exposure");
  return curve;
}

ScreenMap DecodeScreen(const std::filesystem::path& folder, const Rig& rig, const FringeSpec& fringes, const ResponseCurve& response,
                       const PhaseOptions& o) {
  o.Check();
  const std::vector<cv::Mat> photos = LoadSequence(folder, rig, fringes);
  const cv::Mat& black = photos[0];
  const cv::Mat& white = photos[1];
  int lit = 0, saturated = 0;
  for (int r = 0; r < black.rows; ++r)
    for (int c = 0; c < black.cols; ++c) {
      if (white.at<std::uint8_t>(r, c) - black.at<std::uint8_t>(r, c) < o.min_swing_dn) continue;
      ++lit;
      saturated += white.at<std::uint8_t>(r, c) >= 255;
    }
  if (lit > 0 && saturated > o.max_saturated * lit)
    throw Error((folder / "white.png").string() + ": " + Str(100.0 * saturated / lit) + "% of the pixels that see the screen are saturated (255); the limit is " +
                Str(100 * o.max_saturated) + "%. Lower the camera's exposure or the screen's brightness and photograph again.");

  // LUT: photo value -> code, per pixel through its own black and white.
  const int N = fringes.shifts, P = static_cast<int>(fringes.periods_px.size());
  ScreenMap map;
  map.x_px = cv::Mat(black.size(), CV_64F, cv::Scalar(std::nan("")));
  map.y_px = cv::Mat(black.size(), CV_64F, cv::Scalar(std::nan("")));
  map.confidence = cv::Mat(black.size(), CV_32F, cv::Scalar(0));
  std::vector<double> cos_k(N), sin_k(N);
  for (int k = 0; k < N; ++k) cos_k[k] = std::cos(kTwoPi * k / N), sin_k[k] = std::sin(kTwoPi * k / N);
  tbb::parallel_for(0, black.rows, [&](int r) {
    for (int c = 0; c < black.cols; ++c) {
      const double b0 = black.at<std::uint8_t>(r, c), swing = white.at<std::uint8_t>(r, c) - b0;
      if (swing < o.min_swing_dn) continue;
      double position[2] = {0, 0}, confidence = 1;
      bool ok = true;
      for (int d = 0; d < 2 && ok; ++d) {
        double unwrapped = 0;  // phase of the current period, radians, absolute
        for (int p = 0; p < P && ok; ++p) {
          double S = 0, C = 0;
          for (int k = 0; k < N; ++k) {
            const cv::Mat& photo = photos[2 + (d * P + p) * N + k];
            const double code = response.ToCode((photo.at<std::uint8_t>(r, c) - b0) / swing);
            S += code * sin_k[k];
            C += code * cos_k[k];
          }
          const double modulation = 2.0 / N * std::hypot(S, C) / 127.5;
          if (modulation < o.min_modulation) ok = false;
          double wrapped = std::atan2(S, C);
          if (wrapped < 0) wrapped += kTwoPi;
          if (p == 0) {
            unwrapped = wrapped;
          } else {
            const double predicted = unwrapped * fringes.periods_px[p - 1] / fringes.periods_px[p];
            const double order = std::round((predicted - wrapped) / kTwoPi);
            const double residual = (predicted - wrapped) / kTwoPi - order;
            if (std::abs(residual) > o.max_unwrap_residual) ok = false;
            unwrapped = wrapped + kTwoPi * order;
          }
          if (p == P - 1) confidence = std::min(confidence, modulation);
        }
        position[d] = unwrapped / kTwoPi * fringes.periods_px[P - 1];
      }
      if (!ok) continue;
      map.x_px.at<double>(r, c) = position[0];
      map.y_px.at<double>(r, c) = position[1];
      map.confidence.at<float>(r, c) = static_cast<float>(std::min(1.0, confidence));
    }
  });
  map.valid = cv::countNonZero(map.confidence > 0);
  if (map.valid < o.min_valid_fraction * black.total())
    throw Error(folder.string() + ": no modulation: only " + std::to_string(map.valid) + " of " + std::to_string(black.total()) +
                " pixels show fringes with a modulation above " + Str(o.min_modulation) +
                " of the black-to-white swing. Is the screen on and showing the sequence in order, in focus enough, and seen in the mirror?");
  return map;
}

}  // namespace anamorph::deflect
