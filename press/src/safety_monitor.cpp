#include "anamorph/press/safety_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"

namespace anamorph::press {

namespace {

RunFault MakeFault(const char* code, std::string message, double t) { return {code, std::move(message), t}; }

}  // namespace

SafetyMonitor::SafetyMonitor(const PressConfig& c, double p_limit, double period)
    : c_(c), p_limit_(p_limit), period_(period), die_radius_mm_(c.sheet().die_radius_mm) {
  PumpModel prior;
  prior.time_constant_s = c.control.pump_time_constant_s;
  prior.dead_time_s = c.control.pump_dead_time_s;
  predictor_.SetModel(prior);
  compliance_l_per_bar_ = c.cavity_volume_l / c.water_bulk_modulus_mpa / 10.0;  // the prior: water alone
}

void SafetyMonitor::SetPumpModel(const PumpModel& model) {
  predictor_.SetModel(model);
  pump_known_ = true;
}

void SafetyMonitor::SetCompliance(double l_per_bar) {
  compliance_l_per_bar_ = std::max(0.0, l_per_bar);
  compliance_known_ = true;
}

std::optional<RunFault> SafetyMonitor::CheckPump(const Measurements& m) {
  const auto& s = c_.safety;
  expected_pump_l_min_ = predictor_.ExpectedAt(m.t_s);
  // Before the purge has identified the pump, its response is the thing being measured.
  if (!pump_known_) {
    t_pump_ok_ = m.t_s;
    return std::nullopt;
  }
  const double tol = std::max(s.pump_feedback_tolerance_l_min, s.pump_feedback_fraction * std::abs(expected_pump_l_min_));
  if (std::abs(m.pump_feedback_l_min - expected_pump_l_min_) <= tol) t_pump_ok_ = m.t_s;
  if (m.t_s - t_pump_ok_ > s.pump_feedback_time_s)
    return MakeFault("PUMP_FEEDBACK", "pump feedback " + Fixed(m.pump_feedback_l_min, 3) + " L/min has not followed the identified pump model (" +
                                          Fixed(expected_pump_l_min_, 3) + " L/min expected, tolerance " + Fixed(tol, 3) + " L/min) for " +
                                          Fixed(m.t_s - t_pump_ok_, 3) + " s (stuck pump?)",
                     m.t_s);
  return std::nullopt;
}

// Water unaccounted for = injected - the dome's cap volume - compliance x pressure.
// Its slope over a window is a leak rate; a sealed cavity keeps it flat.
std::optional<RunFault> SafetyMonitor::CheckBalance(const Measurements& m, const SafetyContext& ctx) {
  const auto& s = c_.safety;
  if (!ctx.balance || !compliance_known_ || ctx.vent_commanded_open || (m.has_vent_feedback && m.vent_feedback)) {
    balance_.clear();
    leak_rate_l_min_ = 0.0;
    t_leak_ = -1.0;
    return std::nullopt;
  }
  if (m.new_height) {
    const double unaccounted = m.volume_at_height_l - CapVolume(die_radius_mm_, m.height_mm) / kMm3PerL -
                               compliance_l_per_bar_ * m.pressure_bar;
    balance_.emplace_back(m.t_height_sample_s, unaccounted);
    while (!balance_.empty() && balance_.front().first < m.t_height_sample_s - s.leak_window_s) balance_.pop_front();
  }
  if (balance_.size() < 5 || balance_.back().first - balance_.front().first < 0.75 * s.leak_window_s) return std::nullopt;
  double st = 0, sv = 0;
  for (const auto& [t, v] : balance_) { st += t; sv += v; }
  const double mt = st / balance_.size(), mv = sv / balance_.size();
  double num = 0, den = 0;
  for (const auto& [t, v] : balance_) { num += (t - mt) * (v - mv); den += (t - mt) * (t - mt); }
  // Water lost makes the dome hold less than was injected: the unaccounted volume grows.
  leak_rate_l_min_ = den > 0 ? 60.0 * num / den : 0.0;
  if (leak_rate_l_min_ > s.leak_limit_l_min) {
    if (t_leak_ < 0) t_leak_ = m.t_s;
    if (m.t_s - t_leak_ >= s.leak_time_s)
      return MakeFault("LEAK", "volume balance: " + Fixed(leak_rate_l_min_, 3) + " L/min of the injected water is not in the dome (> safety.leak_limit_l_min = " +
                                   Fixed(s.leak_limit_l_min, 3) + ", over " + Fixed(s.leak_window_s, 3) + " s, cavity compliance " +
                                   Fixed(compliance_l_per_bar_, 3) + " L/bar): leak?",
                       m.t_s);
  } else {
    t_leak_ = -1.0;
  }
  return std::nullopt;
}

// Klipper-style verify over a whole stroke: far more injected than the dome holds.
std::optional<RunFault> SafetyMonitor::CheckVerify(const Measurements& m, const SafetyContext& ctx) {
  const auto& s = c_.safety;
  if (!ctx.verify || m.t_s - ctx.t_verify_s <= 0.3) {
    t_verify_bad_ = -1.0;
    return std::nullopt;
  }
  const double injected = (m.volume_l - ctx.verify_volume_l) * kMm3PerL;
  const double compress = compliance_l_per_bar_ * kMm3PerL * (m.pressure_bar - ctx.verify_pressure_bar);
  const double expected = CapVolume(die_radius_mm_, m.height_filtered_mm) - CapVolume(die_radius_mm_, ctx.verify_height_mm) + compress;
  const double excess = injected - expected;
  if (excess > (s.verify_tolerance_l + s.verify_fraction * std::abs(expected) / kMm3PerL) * kMm3PerL) {
    if (t_verify_bad_ < 0) t_verify_bad_ = m.t_s;
    if (m.t_s - t_verify_bad_ >= s.verify_time_s)
      return MakeFault("VERIFY", "height " + Fixed(m.height_filtered_mm, 3) + " mm is not rising as expected: " + Fixed(injected / kMm3PerL, 3) +
                                     " L injected, the dome holds " + Fixed(expected / kMm3PerL, 3) + " L (leak or stuck gauge?)",
                       m.t_s);
  } else {
    t_verify_bad_ = -1.0;
  }
  return std::nullopt;
}

std::optional<RunFault> SafetyMonitor::Check(const Measurements& m, const SafetyContext& ctx) {
  const auto& s = c_.safety;
  const double t = m.t_s;
  if (ctx.stop_requested) return MakeFault("STOPPED", "operator stop (SIGINT/SIGTERM)", t);
  if (t > s.max_run_time_s)
    return MakeFault("RUN_TIME", "run time " + Fixed(t, 3) + " s exceeds safety.max_run_time_s = " + Fixed(s.max_run_time_s, 3), t);
  if (m.plc_ok) {
    const RegisterSpec& ps = c_.map.Get("pressure");
    const double p = m.pressure_bar, rate = m.pressure_rate_bar_s;
    if (p < ps.valid_min || p > ps.valid_max)
      return MakeFault("SENSOR_RANGE", "pressure reading " + Fixed(p, 3) + " bar outside the plausible range [" + Fixed(ps.valid_min, 3) + ", " +
                                           Fixed(ps.valid_max, 3) + "] (broken 4-20 mA wire?)",
                       t);
    // A PLC whose watchdog tripped after the last run clears its bit once the
    // host refreshes again: the checks give it half a second.
    const bool grace = ctx.checks && ctx.t_in_state_s < 0.5;
    if (m.fault_word != 0.0 && !grace)
      return MakeFault("PLC_FAULT", "PLC fault word = " + Fixed(m.fault_word, 3) + " (bit 0: PLC watchdog vented the press)", t);
    if (p >= p_limit_ || p + std::max(0.0, rate) * (period_ + c_.modbus.timeout_ms / 1000.0) >= p_limit_)
      return MakeFault("MAX_PRESSURE", "pressure " + Fixed(p, 3) + " bar rising at " + Fixed(rate, 3) + " bar/s reaches the limit " + Fixed(p_limit_, 3) +
                                           " bar (min of safety.max_pressure_bar and the model's instability pressure less the margin)",
                       t);
    if (rate > s.max_pressure_rate_bar_s)
      return MakeFault("PRESSURE_RATE", "pressure rising at " + Fixed(rate, 3) + " bar/s > safety.max_pressure_rate_bar_s = " +
                                            Fixed(s.max_pressure_rate_bar_s, 3),
                       t);
    const bool vent_closed = !ctx.vent_commanded_open && !(m.has_vent_feedback && m.vent_feedback);
    if (vent_closed && t - ctx.t_vent_closed_s > 0.25 && rate < -s.max_pressure_drop_bar_s)
      return MakeFault("PRESSURE_DROP", "pressure falling at " + Fixed(-rate, 3) + " bar/s with the vent closed (burst or leak)", t);
    if (m.has_watchdog_echo && t - m.t_echo_s > s.watchdog_echo_timeout_s && t > s.watchdog_echo_timeout_s)
      return MakeFault("WATCHDOG", "the PLC has not echoed the watchdog for " + Fixed(t - m.t_echo_s, 3) + " s: its watchdog is not working", t);
    if (auto f = CheckPump(m)) return f;
  }
  if (!m.have_height) {
    if (t > std::max(1.0, 4.0 * s.gauge_max_age_ms / 1000.0)) return MakeFault("GAUGE_STALE", "no reading from the height gauge since the start", t);
  } else {
    if (m.new_height && m.step_dt_s >= 0.0) {
      // A jump beyond what the current rise explains over the time between the two samples.
      const double allowed = s.max_height_jump_mm + std::abs(m.height_rate_mm_s) * m.step_dt_s;
      if (std::abs(m.step_to_mm - m.step_from_mm) > allowed)
        return MakeFault("HEIGHT_JUMP", "dome height jumped from " + Fixed(m.step_from_mm, 3) + " to " + Fixed(m.step_to_mm, 3) +
                                            " mm between two gauge samples " + Fixed(m.step_dt_s, 3) + " s apart (burst or slipped sheet?)",
                         t);
    }
    if ((t - m.t_height_sample_s) * 1000.0 > s.gauge_max_age_ms)
      return MakeFault("GAUGE_STALE", "last height reading is " + Fixed((t - m.t_height_sample_s) * 1000.0, 3) + " ms old > safety.gauge_max_age_ms = " +
                                          Fixed(s.gauge_max_age_ms, 3),
                       t);
    if (m.height_mm < c_.gauge.min_mm || m.height_mm > c_.gauge.max_mm)
      return MakeFault("SENSOR_RANGE", "height reading " + Fixed(m.height_mm, 3) + " mm outside the gauge range [" + Fixed(c_.gauge.min_mm, 3) + ", " +
                                           Fixed(c_.gauge.max_mm, 3) + "]",
                       t);
    // Stuck: samples keep coming with one value (between the samples' times;
    // no samples at all is GAUGE_STALE's, with its own limit).
    const double unchanged_s = m.t_height_sample_s - m.t_height_changed_s;
    if (ctx.pump_command_l_min > c_.control.min_flow_l_min && !ctx.vent_commanded_open && unchanged_s > s.gauge_stuck_s)
      return MakeFault("GAUGE_STUCK", "height reading stuck at " + Fixed(m.height_mm, 3) + " mm for " + Fixed(unchanged_s, 3) +
                                          " s of gauge samples while pumping",
                       t);
  }
  if (m.plc_ok) {
    if (auto f = CheckBalance(m, ctx)) return f;
    if (auto f = CheckVerify(m, ctx)) return f;
  }
  return std::nullopt;
}

}  // namespace anamorph::press
