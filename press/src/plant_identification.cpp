#include "anamorph/press/plant_identification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

namespace {

// First-order lag of x towards u over dt.
double Lag(double x, double u, double dt, double tau) { return u + (x - u) * std::exp(-dt / tau); }

// Unit-gain response at every sample time to the commands delayed by `dead`,
// each command held until the next one (zero-order hold), starting at rest.
std::vector<double> Response(const std::vector<PumpSample>& s, double tau, double dead) {
  std::vector<double> x(s.size(), 0.0);
  double state = 0.0, t = s.empty() ? 0.0 : s.front().t_s;
  double u = 0.0;  // input acting now
  size_t next = 0; // next command to take effect (at s[next].t_s + dead)
  for (size_t i = 0; i < s.size(); ++i) {
    const double ti = s[i].t_s;
    while (next < s.size() && s[next].command_time() + dead <= ti) {
      const double te = std::max(t, s[next].command_time() + dead);
      state = Lag(state, u, te - t, tau);
      t = te;
      u = s[next].command_l_min;
      ++next;
    }
    state = Lag(state, u, ti - t, tau);
    t = ti;
    x[i] = state;
  }
  return x;
}

struct Fit {
  double tau = 0.0, dead = 0.0, gain = 0.0, rms = std::numeric_limits<double>::infinity();
};

Fit Evaluate(const std::vector<PumpSample>& s, double tau, double dead) {
  const std::vector<double> x = Response(s, tau, dead);
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    sxy += x[i] * s[i].feedback_l_min;
    sxx += x[i] * x[i];
  }
  Fit f{tau, dead, sxx > 0.0 ? sxy / sxx : 0.0, 0.0};
  double ss = 0.0;
  for (size_t i = 0; i < s.size(); ++i) ss += std::pow(s[i].feedback_l_min - f.gain * x[i], 2);
  f.rms = std::sqrt(ss / std::max<size_t>(1, s.size()));
  return f;
}

}  // namespace

PumpIdentification IdentifyPump(const std::vector<PumpSample>& samples, double max_command_l_min, const IdentifyOptions& o) {
  PumpIdentification r;
  double step = 0.0;
  for (const auto& s : samples) step = std::max(step, s.command_l_min);
  if (samples.size() < 10 || step <= 0.0) {
    r.problem = "no pump step response was recorded (" + std::to_string(samples.size()) + " samples)";
    return r;
  }
  // Coarse grid (log-spaced lag, linear dead time), then a finer one around the best.
  const double tau_lo = 0.005, tau_hi = 2.0 * o.max_time_constant_s, dead_hi = 2.0 * o.max_dead_time_s + 0.05;
  Fit best;
  for (int i = 0; i <= 48; ++i) {
    const double tau = tau_lo * std::pow(tau_hi / tau_lo, i / 48.0);
    for (double dead = 0.0; dead <= dead_hi + 1e-9; dead += 0.02) {
      const Fit f = Evaluate(samples, tau, dead);
      if (f.rms < best.rms) best = f;
    }
  }
  const Fit coarse = best;
  for (int i = -15; i <= 15; ++i) {
    const double tau = coarse.tau * std::pow(1.15, i / 15.0);
    for (double dead = std::max(0.0, coarse.dead - 0.02); dead <= coarse.dead + 0.02 + 1e-9; dead += 0.002) {
      const Fit f = Evaluate(samples, tau, dead);
      if (f.rms < best.rms) best = f;
    }
  }
  PumpModel& m = r.model;
  m.time_constant_s = best.tau;
  m.dead_time_s = best.dead;
  m.gain = best.gain;
  m.max_flow_l_min = best.gain * max_command_l_min;
  m.rms_l_min = best.rms;
  m.identified = true;
  const double span = samples.back().t_s - samples.front().t_s;
  if (std::abs(m.gain - 1.0) > o.gain_tolerance)
    r.problem = "the pump delivers " + Fixed(m.gain, 3) + " x its command in steady state (allowed 1 +- identify.gain_tolerance = " +
                Fixed(o.gain_tolerance, 3) + "): check the pump, or the scale of the pump_command / pump_feedback registers";
  else if (m.time_constant_s > o.max_time_constant_s)
    r.problem = "pump time constant " + Fixed(m.time_constant_s, 3) + " s > identify.max_time_constant_s = " + Fixed(o.max_time_constant_s, 3) +
                " s: the pump responds too slowly to stop the dome in time";
  else if (m.dead_time_s > o.max_dead_time_s)
    r.problem = "pump dead time " + Fixed(m.dead_time_s, 3) + " s > identify.max_dead_time_s = " + Fixed(o.max_dead_time_s, 3) + " s";
  else if (m.rms_l_min > o.max_fit_rms_fraction * step)
    r.problem = "the pump feedback does not follow a first-order lag with dead time (rms residual " + Fixed(m.rms_l_min, 3) +
                " L/min > identify.max_fit_rms_fraction x the " + Fixed(step, 3) + " L/min step): stuck or erratic pump?";
  else if (span < o.settle_time_constants * m.time_constant_s + m.dead_time_s)
    r.problem = "the step response was recorded for " + Fixed(span, 3) + " s, shorter than identify.settle_time_constants x the time constant " +
                Fixed(m.time_constant_s, 3) + " s + dead time (raise identify.max_s)";
  return r;
}

void PumpPredictor::Command(double t_s, double command_l_min) {
  if (t_ < 0.0) t_ = t_s;
  commands_.emplace_back(t_s, command_l_min);
}

double PumpPredictor::ExpectedAt(double t_s) {
  if (t_ < 0.0 || t_s <= t_) return expected_;
  const double dead = model_.dead_time_s, tau = model_.time_constant_s;
  // The input acting at time t is the last command written at or before t - dead.
  auto input_at = [&](double t) {
    double u = 0.0;
    for (const auto& [tc, c] : commands_)
      if (tc + dead <= t + 1e-12) u = c;
    return model_.gain * u;
  };
  double t = t_;
  for (const auto& [tc, c] : commands_) {
    const double te = tc + dead;
    if (te > t && te <= t_s) {
      expected_ = Lag(expected_, input_at(t), te - t, tau);
      t = te;
    }
  }
  expected_ = Lag(expected_, input_at(t), t_s - t, tau);
  t_ = t_s;
  // Keep the command acting now and the ones still to come.
  while (commands_.size() > 1 && commands_[1].first + dead <= t_s + 1e-12) commands_.erase(commands_.begin());
  return expected_;
}

ComplianceFit FitCompliance(const std::vector<ComplianceSample>& samples, const IdentifyOptions& o) {
  ComplianceFit f;
  f.samples = static_cast<int>(samples.size());
  if (samples.size() < 5) {
    f.problem = "too few samples (" + std::to_string(samples.size()) + ") on the first stroke to fit the cavity compliance";
    return f;
  }
  double sp = 0, su = 0, spp = 0, spu = 0;
  for (const auto& s : samples) {
    sp += s.pressure_bar;
    su += s.unaccounted_l;
    spp += s.pressure_bar * s.pressure_bar;
    spu += s.pressure_bar * s.unaccounted_l;
  }
  const double n = static_cast<double>(samples.size());
  const double den = n * spp - sp * sp;
  if (den <= 1e-12) {
    f.problem = "the pressure did not change during the compliance fit";
    return f;
  }
  f.compliance_l_per_bar = (n * spu - sp * su) / den;
  f.offset_l = (su - f.compliance_l_per_bar * sp) / n;
  double ss = 0;
  for (const auto& s : samples) ss += std::pow(s.unaccounted_l - f.offset_l - f.compliance_l_per_bar * s.pressure_bar, 2);
  f.rms_l = std::sqrt(ss / n);
  if (f.compliance_l_per_bar > o.max_compliance_l_per_bar)
    f.problem = "cavity compliance " + Fixed(f.compliance_l_per_bar, 3) + " L/bar > identify.max_compliance_l_per_bar = " +
                Fixed(o.max_compliance_l_per_bar, 3) + " L/bar: air left under the sheet (raise control.purge_volume_l) or a leak";
  else if (f.compliance_l_per_bar < -o.max_compliance_l_per_bar)
    f.problem = "cavity compliance " + Fixed(f.compliance_l_per_bar, 3) +
                " L/bar is negative: the height gauge and the pump totaliser disagree (check the gauge scale and the volume register)";
  return f;
}

}  // namespace anamorph::press
