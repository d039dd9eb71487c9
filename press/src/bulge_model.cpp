#include "anamorph/press/bulge_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

namespace {

// Bisection for the root of an increasing function on [lo, hi].
template <typename F>
double Bisect(F f, double lo, double hi, int iterations = 80) {
  for (int i = 0; i < iterations; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (f(mid) < 0.0) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double DomeRadius(double a, double h) {
  if (h <= 0.0) return std::numeric_limits<double>::infinity();
  return (a * a + h * h) / (2.0 * h);
}

double CapVolume(double a, double h) {
  return std::numbers::pi * h * (3.0 * a * a + h * h) / 6.0;
}

double HeightFromVolume(double a, double v) {
  if (v <= 0.0) return 0.0;
  // CapVolume is increasing in h; h <= 2V/(pi a^2) (cylinder bound).
  const double hi = 2.0 * v / (std::numbers::pi * a * a) + 1.0;
  return Bisect([&](double h) { return CapVolume(a, h) - v; }, 0.0, hi, 70);
}

double PoleStrain(double a, double h) { return std::log1p((h * h) / (a * a)); }

double HeightFromStrain(double a, double eps1) {
  if (eps1 <= 0.0) return 0.0;
  return a * std::sqrt(std::expm1(eps1));
}

void Sheet::Check() const {
  if (!(die_radius_mm > 0.0)) {
    std::ostringstream s;
    s << "die radius = " << die_radius_mm << " mm: must be > 0 (set die.diameter_mm)";
    throw Error(s.str());
  }
  if (!(thickness_mm > 0.0) || thickness_mm > 0.1 * die_radius_mm) {
    std::ostringstream s;
    s << "sheet.thickness_mm = " << thickness_mm << ": must be > 0 and at most a tenth of the die radius (membrane model)";
    throw Error(s.str());
  }
}

BulgeModel::BulgeModel(const Material& material, const Sheet& sheet) : material_(material), sheet_(sheet) {
  material_.Check();
  sheet_.Check();
}

double BulgeModel::InstabilityHeightMm() const {
  FindInstability();
  return instability_h_;
}

double BulgeModel::InstabilityPressureMpa() const {
  FindInstability();
  return instability_p_;
}

void BulgeModel::FindInstability() const {
  if (instability_known_) return;
  instability_known_ = true;
  // Instability: maximum of the loading pressure, found by a coarse scan and
  // golden-section refinement (the curve is unimodal in practice).
  const double a = sheet_.die_radius_mm;
  double best_h = 0.0, best_p = 0.0;
  const int steps = 400;
  for (int i = 1; i <= steps; ++i) {
    const double h = a * i / static_cast<double>(steps);
    const double p = LoadingPressureMpa(h);
    if (p > best_p) { best_p = p; best_h = h; }
  }
  double lo = std::max(0.0, best_h - a / steps), hi = std::min(a, best_h + a / steps);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int i = 0; i < 60; ++i) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (LoadingPressureMpa(x1) > LoadingPressureMpa(x2)) hi = x2; else lo = x1;
  }
  instability_h_ = 0.5 * (lo + hi);
  instability_p_ = LoadingPressureMpa(instability_h_);
}

double BulgeModel::BiaxialModulusMpa() const {
  return material_.youngs_modulus_mpa / (1.0 - material_.poisson_ratio);
}

double BulgeModel::PoleThicknessMm(double h) const {
  const double a = sheet_.die_radius_mm;
  const double x = 1.0 + (h * h) / (a * a);
  return sheet_.thickness_mm / (x * x);
}

double BulgeModel::LoadingStressMpa(double eps1) const {
  if (eps1 <= 0.0) return 0.0;
  const double eb = BiaxialModulusMpa();
  const double k = material_.k_mpa, e0 = material_.eps0, n = material_.n;
  const double yield = k * std::pow(e0, n);
  if (eb * eps1 <= yield) return eb * eps1;
  // sigma = K (eps0 + 2 (eps1 - sigma / Eb))^n: the residual is increasing and
  // convex in sigma, so Newton from the upper end of the bracket converges
  // monotonically (a handful of steps where bisection took 60; the simulated
  // press calls this thousands of times per simulated second).
  double lo = yield, hi = eb * eps1, s = hi;
  for (int i = 0; i < 60; ++i) {
    const double base = e0 + 2.0 * std::max(0.0, eps1 - s / eb);
    const double power = std::pow(base, n);
    const double f = s - k * power;
    if (f < 0.0) lo = s; else hi = s;
    const double df = 1.0 + 2.0 * k * n * power / base / eb;
    double next = s - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // safeguard: stay in the bracket
    if (std::abs(next - s) <= 1e-13 * hi) return next;
    s = next;
  }
  return s;
}

double BulgeModel::StressMpa(double eps1, double eps1_plastic) const {
  if (eps1 <= eps1_plastic) return 0.0;
  const double elastic = BiaxialModulusMpa() * (eps1 - eps1_plastic);
  // Below the initial yield stress the loading curve cannot be lower.
  if (elastic <= material_.k_mpa * std::pow(material_.eps0, material_.n)) return elastic;
  return std::min(elastic, LoadingStressMpa(eps1));
}

double BulgeModel::PlasticStrainAfterLoading(double eps1) const {
  return std::max(0.0, eps1 - LoadingStressMpa(eps1) / BiaxialModulusMpa());
}

double BulgeModel::LoadingPressureMpa(double h) const { return PressureMpa(h, 0.0); }

double BulgeModel::PressureMpa(double h, double eps1_plastic) const {
  if (h <= 0.0) return 0.0;
  const double a = sheet_.die_radius_mm;
  const double sigma = StressMpa(PoleStrain(a, h), eps1_plastic);
  return 2.0 * PoleThicknessMm(h) * sigma / DomeRadius(a, h);
}

double BulgeModel::HeightAtPressure(double p, double eps1_plastic) const {
  const double a = sheet_.die_radius_mm;
  const double h_plastic = HeightFromStrain(a, eps1_plastic);
  if (p <= 0.0) return h_plastic;
  // Pressure rises with height from the plastic height up to the loading curve;
  // search up to the instability height (beyond it the sheet bursts).
  const double hi = std::max(InstabilityHeightMm(), h_plastic);
  if (PressureMpa(hi, eps1_plastic) <= p) return hi;
  return Bisect([&](double h) { return PressureMpa(h, eps1_plastic) - p; }, h_plastic, hi, 70);
}

double BulgeModel::LoadingHeightAtPressure(double p) const { return HeightAtPressure(p, 0.0); }

double BulgeModel::UnloadedHeight(double loaded_h) const {
  const double a = sheet_.die_radius_mm;
  return HeightFromStrain(a, PlasticStrainAfterLoading(PoleStrain(a, loaded_h)));
}

double BulgeModel::LoadedHeightForUnloaded(double unloaded_h) const {
  if (unloaded_h <= 0.0) return 0.0;
  const double hi = unloaded_h + sheet_.die_radius_mm;
  return Bisect([&](double h) { return UnloadedHeight(h) - unloaded_h; }, unloaded_h, hi, 70);
}

}  // namespace anamorph::press
