#include "anamorph/press/swift_fit.h"

#include <ceres/ceres.h>

#include <cmath>
#include <sstream>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

void SwiftFitOptions::Check() const {
  auto rule = [](bool ok, const char* f, double v, const char* r) {
    if (!ok) {
      std::ostringstream s;
      s << "calibrate." << f << " = " << v << ": " << r;
      throw Error(s.str());
    }
  };
  rule(prior_weight >= 0.0, "prior_weight", prior_weight, "must be >= 0");
  rule(min_pressure_bar >= 0.0, "min_pressure_bar", min_pressure_bar, "must be >= 0");
  rule(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  rule(max_samples >= 3, "max_samples", max_samples, "must be >= 3");
}

namespace {

Material WithParams(const Material& base, const double* x) {
  Material m = base;
  m.k_mpa = std::exp(x[0]);
  m.eps0 = std::exp(x[1]);
  m.n = x[2];
  return m;
}

// Residual of one sample: model pressure minus measured, in bar.
struct PressureResidual {
  PressureResidual(const Material& base, const Sheet& sheet, BulgeSample s) : base_(base), sheet_(sheet), s_(s) {}
  bool operator()(const double* x, double* residual) const {
    Material m = WithParams(base_, x);
    if (!(m.n > 0.01 && m.n < 0.99 && m.eps0 > 1e-6 && m.eps0 < 0.9)) return false;
    const BulgeModel model(m, sheet_);
    residual[0] = 10.0 * model.LoadingPressureMpa(s_.height_mm) - s_.pressure_bar;
    return true;
  }
  Material base_;
  Sheet sheet_;
  BulgeSample s_;
};

struct PriorResidual {
  PriorResidual(const double* x0, double w) : w_(w) { for (int i = 0; i < 3; ++i) x0_[i] = x0[i]; }
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = T(w_) * (x[0] - T(x0_[0])) / T(0.3);
    r[1] = T(w_) * (x[1] - T(x0_[1])) / T(1.0);
    r[2] = T(w_) * (x[2] - T(x0_[2])) / T(0.1);
    return true;
  }
  double x0_[3];
  double w_;
};

double Rms(const std::vector<BulgeSample>& s, const Material& m, const Sheet& sheet) {
  const BulgeModel model(m, sheet);
  double sum = 0.0;
  for (const auto& x : s) {
    const double r = 10.0 * model.LoadingPressureMpa(x.height_mm) - x.pressure_bar;
    sum += r * r;
  }
  return s.empty() ? 0.0 : std::sqrt(sum / s.size());
}

}  // namespace

SwiftFitSummary FitSwift(const std::vector<BulgeSample>& all, const Material& prior, const Sheet& sheet,
                         const SwiftFitOptions& options) {
  options.Check();
  prior.Check();
  sheet.Check();
  std::vector<BulgeSample> usable;
  for (const auto& s : all)
    if (s.pressure_bar >= options.min_pressure_bar && s.height_mm > 0.0 && std::isfinite(s.pressure_bar)) usable.push_back(s);
  if (usable.size() < 3)
    throw Error("calibration needs at least 3 loading samples above " + std::to_string(options.min_pressure_bar) +
                " bar, got " + std::to_string(usable.size()) + " (was the run formed at all?)");
  std::vector<BulgeSample> samples;
  const size_t stride = (usable.size() + options.max_samples - 1) / options.max_samples;
  for (size_t i = 0; i < usable.size(); i += stride) samples.push_back(usable[i]);

  SwiftFitSummary out;
  out.samples = static_cast<int>(samples.size());
  out.rms_before_bar = Rms(samples, prior, sheet);
  double x[3] = {std::log(prior.k_mpa), std::log(prior.eps0), prior.n};
  const double x0[3] = {x[0], x[1], x[2]};
  ceres::Problem problem;
  for (const auto& s : samples)
    problem.AddResidualBlock(new ceres::NumericDiffCostFunction<PressureResidual, ceres::CENTRAL, 1, 3>(
                                 new PressureResidual(prior, sheet, s)),
                             nullptr, x);
  if (options.prior_weight > 0.0)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, 3, 3>(
                                 new PriorResidual(x0, options.prior_weight * std::sqrt(static_cast<double>(samples.size())))),
                             nullptr, x);
  problem.SetParameterLowerBound(x, 2, 0.05);
  problem.SetParameterUpperBound(x, 2, 0.9);
  problem.SetParameterLowerBound(x, 1, std::log(1e-4));
  problem.SetParameterUpperBound(x, 1, std::log(0.5));
  ceres::Solver::Options so;
  so.max_num_iterations = options.max_iterations;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.material = WithParams(prior, x);
  out.material.name = prior.name + " (fitted)";
  out.rms_after_bar = Rms(samples, out.material, sheet);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.report = summary.BriefReport();
  return out;
}

}  // namespace anamorph::press
