// The done-when of deflectometry (issue 18): a simulated rippled 1000 mm dome
// with a 5 um dent, measured with the smooth sphere as the height prior.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/decode.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/error.h"

namespace anamorph::deflect {
namespace {

namespace fs = std::filesystem;

double AngleUrad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.normalized().cross(b.normalized()).norm(), a.normalized().dot(b.normalized())) * 1e6;
}

DomeOptions Smooth() { return DomeOptions{}; }
DomeOptions Rippled(bool dent) {
  DomeOptions o;
  o.ripple_amplitude_mm = 0.1;
  o.ripple_wavelength_mm = 150;
  o.dent_depth_mm = dent ? 0.005 : 0;
  o.dent_center_mm = Eigen::Vector2d(200, -150);
  o.dent_sigma_mm = 20;
  return o;
}

fs::path Scratch(const std::string& name) {
  const fs::path p = fs::path(ANAMORPH_BINARY_DIR) / "test_scratch" / ("deflect_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

struct Figures {
  double mean_error_urad = 0, prior_mean_urad = 0, coverage = 0, dent_peak_urad = 0, background_rms_urad = 0;
};

Figures Measure(const fs::path& rig, bool calibrate) {
  if (calibrate) {
    CalibrationReport report;
    const Rig calibrated = Calibrate(rig, CalibrateOptions{}, &report);
    SaveRig(rig / "rig.json", calibrated);
    std::cout << "calibration: " << CalibrationReportJson(report);
  }
  const mesh::TriMesh prior = MakeDome(Smooth());
  const DecodeResult r = Decode(rig, prior, DecodeOptions{});
  const DomeOptions truth = Rippled(true), ripple_only = Rippled(false), sphere = Smooth();
  Figures f;
  double sum = 0, prior_sum = 0;
  int n = 0;
  for (int v = 0; v < r.mirror.NumVertices(); ++v) {
    if (!r.measured[v]) continue;
    const double x = r.mirror.V(v, 0), y = r.mirror.V(v, 1);
    sum += AngleUrad(r.mirror.N.row(v).transpose(), truth.Normal(x, y));
    prior_sum += AngleUrad(sphere.Normal(x, y), truth.Normal(x, y));
    ++n;
  }
  f.mean_error_urad = sum / n;
  f.prior_mean_urad = prior_sum / n;
  f.coverage = r.coverage;
  // The slope map minus the ripple's known slopes leaves the dent.
  double background = 0;
  int background_n = 0;
  const GridMap& gx = r.slope_x_urad;
  for (int j = 0; j < gx.ny; ++j)
    for (int i = 0; i < gx.nx; ++i) {
      const double sx = gx.at(i, j), sy = r.slope_y_urad.at(i, j);
      if (!std::isfinite(sx)) continue;
      const double x = gx.x0 + i * gx.spacing, y = gx.y0 + j * gx.spacing;
      const Eigen::Vector3d nr = ripple_only.Normal(x, y), ns = sphere.Normal(x, y);
      const double ex = sx - (std::atan(-nr.x() / nr.z()) - std::atan(-ns.x() / ns.z())) * 1e6;
      const double ey = sy - (std::atan(-nr.y() / nr.z()) - std::atan(-ns.y() / ns.z())) * 1e6;
      const double residual = std::hypot(ex, ey);
      const double d = (Eigen::Vector2d(x, y) - truth.dent_center_mm).norm();
      if (d < 2 * truth.dent_sigma_mm) f.dent_peak_urad = std::max(f.dent_peak_urad, residual);
      if (d > 4 * truth.dent_sigma_mm) background += residual * residual, ++background_n;
    }
  f.background_rms_urad = std::sqrt(background / background_n);
  std::cout << "mean normal error " << f.mean_error_urad << " urad (" << f.mean_error_urad * 180e-6 / std::numbers::pi
            << " deg), prior alone " << f.prior_mean_urad << " urad (" << f.prior_mean_urad * 180e-6 / std::numbers::pi
            << " deg), coverage " << 100 * f.coverage << "%, dent peak " << f.dent_peak_urad << " urad, background rms "
            << f.background_rms_urad << " urad, " << r.iterations << " iterations\n";
  return f;
}

void ExpectDoneWhen(const Figures& f, double max_error_urad) {
  EXPECT_LE(f.mean_error_urad, max_error_urad);
  EXPECT_GE(f.coverage, 0.90);
  // 0.1 mm over 150 mm: slopes up to 0.24 deg, mean |slope| 0.15 deg.
  EXPECT_NEAR(f.prior_mean_urad * 180e-6 / std::numbers::pi, 0.15, 0.015);
  // The dent's slope peaks at depth / sigma * exp(-1/2) = 152 urad.
  EXPECT_GT(f.dent_peak_urad, 100);
  EXPECT_LT(f.dent_peak_urad, 220);
}

// The dent stands out of the rest of the slope map (minus the ripple).
void ExpectDentStandsOut(const Figures& f, double factor) { EXPECT_LT(f.background_rms_urad, f.dent_peak_urad / factor); }

TEST(DeflectMeasurement, RecoversRippleAndDentAtOneAndTwiceTheNoise) {
  const mesh::TriMesh mirror = MakeDome(Rippled(true));
  SimulateOptions o;
  const auto start = std::chrono::steady_clock::now();
  o.progress = [&](const std::string& s) {  // progress only, nothing asserted on time
    std::cout << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s: " << s << std::endl;
  };
  const fs::path one = Scratch("noise1");
  Simulate(mirror, one, o);
  const Figures base = Measure(one, false);
  ExpectDoneWhen(base, 87.3);  // 0.005 deg
  ExpectDentStandsOut(base, 4);

  o.noise_dn *= 2;
  o.seed = 2;
  const fs::path two = Scratch("noise2");
  Simulate(mirror, two, o);
  const Figures noisy = Measure(two, false);
  ExpectDoneWhen(noisy, 2 * base.mean_error_urad);
  ExpectDentStandsOut(noisy, 4);

  // The same photos with the rig calibrated from its own ChArUco, marker and
  // reference photos (no truth used): the same done-when, at both noise levels
  // (measured 28 and 45 urad). The calibration's residual errors leave a smooth
  // slope background (35 and 54 urad RMS), so the dent stands 4.8 and 3.5 x
  // above it rather than 6 x.
  const Figures calibrated = Measure(one, true);
  ExpectDoneWhen(calibrated, 87.3);
  ExpectDentStandsOut(calibrated, 3);
  const Figures calibrated_noisy = Measure(two, true);
  ExpectDoneWhen(calibrated_noisy, 2 * calibrated.mean_error_urad);
  ExpectDentStandsOut(calibrated_noisy, 3);
  fs::remove_all(one);
  fs::remove_all(two);
}

}  // namespace
}  // namespace anamorph::deflect
