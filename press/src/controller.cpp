#include "anamorph/press/controller.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <future>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/loop_stats.h"
#include "anamorph/press/modbus_press_hardware.h"
#include "anamorph/press/run_log.h"
#include "anamorph/press/run_plot.h"
#include "anamorph/press/swift_fit.h"

namespace anamorph::press {

int RunSummary::ExitStatus() const {
  if (state == "done") return kRunDone;
  return vent_confirmed() ? kRunVented : kRunVentNotConfirmed;
}

std::string RunSummary::ToJson() const {
  nlohmann::json f = nlohmann::json::array();
  for (const auto& x : faults) f.push_back({{"code", x.code}, {"message", x.message}, {"t_s", x.t_s}});
  auto time_or_null = [](double t) { return t >= 0.0 ? nlohmann::json(t) : nlohmann::json(nullptr); };
  const PumpModel& pump = identification.pump;
  nlohmann::json ident = {
      {"pump_identified", pump.identified},
      {"pump_time_constant_s", pump.time_constant_s},
      {"pump_dead_time_s", pump.dead_time_s},
      {"pump_gain", pump.gain},
      {"pump_max_flow_l_min", pump.max_flow_l_min},
      {"pump_fit_rms_l_min", pump.rms_l_min},
      {"compliance_identified", identification.compliance_identified},
      {"compliance_l_per_bar", identification.compliance_l_per_bar},
      {"compliance_fit_rms_l", identification.compliance_rms_l},
      {"compliance_samples", identification.compliance_samples}};
  nlohmann::json j = {{"target_height_mm", target_height_mm},
                      {"final_height_mm", final_height_mm >= 0.0 ? nlohmann::json(final_height_mm) : nlohmann::json(nullptr)},
                      {"max_height_mm", max_height_mm},
                      {"peak_pressure_bar", peak_pressure_bar},
                      {"state", state},
                      {"exit_status", ExitStatus()},
                      {"faults", f},
                      {"vent_commanded_t_s", time_or_null(vent_commanded_t_s)},
                      {"vent_confirmed_t_s", time_or_null(vent_confirmed_t_s)},
                      {"vent_confirmed", vent_confirmed()},
                      {"vent_not_confirmed", vent_not_confirmed},
                      {"identification", ident},
                      {"hardware", hardware},
                      {"loop_rate_hz", loop.rate_hz},
                      {"loop_period_p50_ms", loop.p50_ms},
                      {"loop_period_p99_ms", loop.p99_ms},
                      {"loop_period_max_ms", loop.max_ms},
                      {"loops", loop.loops},
                      {"duration_s", duration_s},
                      {"pressure_limit_bar", pressure_limit_bar},
                      {"loaded_heights_mm", loaded_heights_mm},
                      {"unloaded_heights_mm", unloaded_heights_mm},
                      {"unloaded_raw_mm", unloaded_raw_mm},
                      {"springback_mm", springback_mm},
                      {"steps", steps},
                      {"notes", notes},
                      {"modbus_transactions", modbus_transactions},
                      {"modbus_failures", modbus_failures}};
  if (fitted)
    j["fitted_material"] = {{"k_mpa", fitted_material.k_mpa}, {"eps0", fitted_material.eps0}, {"n", fitted_material.n}};
  return j.dump(2) + "\n";
}

namespace {


// Dome rise per litre is smallest flat: the worst case of a volume added.
double WorstRiseMm(const PressConfig& c, double volume_l) {
  const double a = c.sheet().die_radius_mm;
  return volume_l * kMm3PerL / (std::numbers::pi * a * a / 2.0);
}

}  // namespace

void CheckWatchdogBudget(const PressConfig& c) {
  const double volume_l = c.safety.plc_watchdog_timeout_s * c.control.max_flow_l_min / 60.0;
  const double rise = WorstRiseMm(c, volume_l);
  if (rise > c.safety.watchdog_overshoot_budget_mm) {
    std::ostringstream s;
    s.precision(3);
    s << "safety.plc_watchdog_timeout_s = " << c.safety.plc_watchdog_timeout_s << " s x control.max_flow_l_min = " << c.control.max_flow_l_min
      << " L/min = " << volume_l << " L could raise the dome by " << rise << " mm after the host stops, more than "
      << "safety.watchdog_overshoot_budget_mm = " << c.safety.watchdog_overshoot_budget_mm
      << " mm: lower the PLC's watchdog timeout (and the value here) or control.max_flow_l_min";
    throw Error(s.str());
  }
}

namespace {

enum class State { kChecks, kPurge, kFill, kForm, kApproach, kHold, kUnload, kSettle, kRefit, kVent, kMeasure, kDone, kFaulted };

const char* Name(State s) {
  switch (s) {
    case State::kChecks: return "checks";
    case State::kPurge: return "purge";
    case State::kFill: return "fill";
    case State::kForm: return "form";
    case State::kApproach: return "approach";
    case State::kHold: return "hold";
    case State::kUnload: return "unload";
    case State::kSettle: return "settle";
    case State::kRefit: return "refit";
    case State::kVent: return "vent";
    case State::kMeasure: return "measure";
    case State::kDone: return "done";
    case State::kFaulted: return "faulted";
  }
  return "?";
}

// Least-squares slope of (t, v) pairs.
double Slope(const std::deque<std::pair<double, double>>& d) {
  if (d.size() < 2) return 0.0;
  double st = 0, sv = 0;
  for (const auto& [t, v] : d) { st += t; sv += v; }
  const double mt = st / d.size(), mv = sv / d.size();
  double num = 0, den = 0;
  for (const auto& [t, v] : d) { num += (t - mt) * (v - mv); den += (t - mt) * (t - mt); }
  return den > 0 ? num / den : 0.0;
}

double Mean(const std::deque<std::pair<double, double>>& d) {
  if (d.empty()) return 0.0;
  double s = 0;
  for (const auto& x : d) s += x.second;
  return s / d.size();
}

struct Average {
  double sum = 0;
  long n = 0;
  void Add(double v) { sum += v; ++n; }
  double mean() const { return n ? sum / n : 0.0; }
  void Reset() { *this = Average{}; }
};

class Controller {
 public:
  Controller(const PressConfig& c, const RunOptions& o, PressHardware& hw)
      : c_(c),
        o_(o),
        hw_(hw),
        model_(c.material, c.sheet()),
        a_(c.sheet().die_radius_mm),
        period_(1.0 / c.control.rate_hz),
        p_limit_(std::min(c.safety.max_pressure_bar, (1.0 - c.safety.instability_margin) * 10.0 * model_.InstabilityPressureMpa())),
        monitor_(c, p_limit_, period_) {
    pump_.time_constant_s = c.control.pump_time_constant_s;
    pump_.dead_time_s = c.control.pump_dead_time_s;
    pump_.max_flow_l_min = c.control.max_flow_l_min;
    if (!o_.progress && !o_.quiet) o_.progress = [](const std::string& s) { std::cerr << s << "\n"; };
  }

  RunSummary Run();

 private:
  // One loop: Read -> Estimate -> Step (the state's function) -> Slew ->
  // SafetyMonitor -> Write -> Log.
  void Estimate(const PressState& s);
  void Step();
  void StepChecks();
  void StepPurge();
  void StepFill();
  void StepStroke();
  void StepHold();
  void StepUnload();
  void StepSettle();
  void StepRefit();
  void StepVent();
  void StepMeasure();
  void StepFaulted();
  void Slew();
  SafetyContext Context() const;
  void Fault(const std::string& code, const std::string& message);
  void Write();
  void Log();
  void OpenRunLog();
  std::string VentNotConfirmedMessage() const;
  void FinishRun();

  void Enter(State s) { state_ = s; t_state_ = t_; avg_h_.Reset(); avg_p_.Reset(); }
  double InState() const { return t_ - t_state_; }
  void StartStroke(double goal, State s);
  void FinishPumpIdentification();
  void SampleCompliance();
  void AfterUnload();
  void Decide();
  void FinishFit(SwiftFitSummary fit);
  double PlasticEstimate() const { return model_.PlasticStrainAfterLoading(PoleStrain(a_, loaded_max_)); }
  double FlowForGoal() const;
  double LagS() const { return pump_.dead_time_s + pump_.time_constant_s; }
  double RunOnVolumeL() const;
  double VolumeAt(double t) const;
  void Header(const std::string& key, const std::string& value);

  PressConfig c_;
  RunOptions o_;
  PressHardware& hw_;
  BulgeModel model_;
  std::optional<BulgeModel> fitted_;
  double a_;
  double period_;
  double p_limit_;
  SafetyMonitor monitor_;
  RunLog log_;
  RunSummary summary_;
  std::vector<LogRow> rows_;
  LoopStats stats_;

  // time and state
  double t_ = 0.0;
  State state_ = State::kChecks;
  double t_state_ = 0.0;
  double t_fault_ = -1.0;
  std::string row_fault_;

  // inputs
  Measurements m_;
  PressState last_;  // the last good PLC read (what is known when the link dies)
  bool have_last_ = false;
  double volume_integrated_ = 0.0;
  double t_last_read_ = -1.0;
  long last_seq_ = -1;
  GaugeSample last_sample_;  // the newest sample of the previous loop
  double h_last_distinct_ = 1e30;
  double last_echo_ = -1.0;
  std::deque<std::pair<double, double>> p_hist_, h_hist_, v_hist_;

  // outputs
  double pump_target_ = 0.0, pump_cmd_ = 0.0;
  bool vent_ = true, inlet_ = false;
  bool vent_written_ = false, inlet_written_ = false, wrote_ = false;
  int coil_refresh_ = 0;
  double t_vent_agree_ = 0.0;
  double t_vent_closed_ = 0.0;
  std::uint16_t watchdog_ = 0;
  double t_written_ = 0.0;  // when this loop's commands went out

  // identification
  PumpModel pump_;  // the prior until the purge identified it
  std::vector<PumpSample> pump_samples_;     // the purge's step response
  std::deque<PumpSample> recent_commands_;   // the last dead time and more
  double t_next_fit_ = 0.0;
  double purge_volume_start_ = 0.0;
  std::vector<ComplianceSample> compliance_samples_;
  bool compliance_done_ = false;
  double p_vent_closed_ = 0.0;

  // forming
  double goal_ = 0.0;
  double volume_entry_ = 0.0, h_entry_ = 0.0, p_entry_ = 0.0;
  double volume_fill_start_ = 0.0;
  double loaded_max_ = 0.0;
  double p_loaded_ = 0.0;
  Average avg_h_, avg_p_;
  std::vector<BulgeSample> loading_samples_;
  double offset_ = 0.0;  // measured minus model unloaded height
  double last_unloaded_ = -1.0;
  std::future<SwiftFitSummary> fit_;
  double t_last_progress_ = -1e9;
};

void Controller::Header(const std::string& key, const std::string& value) { log_.AppendHeader(key, value); }

void Controller::Fault(const std::string& code, const std::string& message) {
  if (state_ == State::kFaulted) return;
  summary_.faults.push_back({code, message, t_});
  row_fault_ = code;
  if (o_.progress) o_.progress("FAULT " + code + " at t=" + Fixed(t_, 3) + " s: " + message + " -> venting");
  Enter(State::kFaulted);
  t_fault_ = t_;
  hw_.OnFault();  // the fault path stays within one timeout per transaction
  pump_target_ = pump_cmd_ = 0.0;
  vent_ = true;
  inlet_ = false;
  summary_.vent_commanded_t_s = t_;
  summary_.vent_confirmed_t_s = -1.0;  // confirmed again after the fault
}

// Totaliser at time t (interpolated between reads; the gauge samples at its own times).
double Controller::VolumeAt(double t) const {
  if (v_hist_.empty()) return m_.volume_l;
  if (t >= v_hist_.back().first) return v_hist_.back().second;
  if (t <= v_hist_.front().first) return v_hist_.front().second;
  for (size_t i = 1; i < v_hist_.size(); ++i) {
    const auto& [t1, v1] = v_hist_[i];
    if (t1 >= t) {
      const auto& [t0, v0] = v_hist_[i - 1];
      return t1 > t0 ? v0 + (v1 - v0) * (t - t0) / (t1 - t0) : v1;
    }
  }
  return v_hist_.back().second;
}

void Controller::Estimate(const PressState& s) {
  m_.t_s = t_;
  m_.plc_ok = s.plc.ok();
  m_.new_height = false;
  if (!s.plc.ok()) {
    Fault(ModbusFaultCode(s.plc.error), s.plc.message);
  } else {
    last_ = s;
    have_last_ = true;
    m_.pressure_bar = s.pressure_bar;
    m_.pump_feedback_l_min = s.pump_feedback_l_min;
    m_.fault_word = s.fault_word;
    m_.has_vent_feedback = s.has_vent_feedback;
    m_.vent_feedback = s.has_vent_feedback ? s.vent_feedback : vent_;
    m_.has_watchdog_echo = s.has_watchdog_echo;
    if (s.has_watchdog_echo && s.watchdog_echo != last_echo_) {
      last_echo_ = s.watchdog_echo;
      m_.t_echo_s = t_;
    }
    p_hist_.emplace_back(t_, s.pressure_bar);
    // Rate over the filter window (at least 5 samples spanning 60 % of it, so a
    // stall followed by two close samples does not turn noise into a rate).
    const double w = std::max(c_.control.filter_window_s, 4.0 * period_);
    while (p_hist_.size() > 5 && p_hist_.front().first < t_ - w) p_hist_.pop_front();
    m_.pressure_rate_bar_s = p_hist_.size() >= 3 && p_hist_.back().first - p_hist_.front().first >= 0.6 * w ? Slope(p_hist_) : 0.0;
    summary_.peak_pressure_bar = std::max(summary_.peak_pressure_bar, s.pressure_bar);
  }
  // Without a totaliser: the feedback over the time since the last read (a late loop is a longer step).
  if (t_last_read_ >= 0.0) volume_integrated_ += m_.pump_feedback_l_min / 60.0 * std::max(0.0, s.t_s - t_last_read_);
  t_last_read_ = s.t_s;
  m_.volume_l = s.plc.ok() && s.has_volume ? s.volume_l : volume_integrated_;
  v_hist_.emplace_back(t_, m_.volume_l);
  while (v_hist_.size() > 2 && v_hist_.front().first < t_ - 1.0) v_hist_.pop_front();
  if (!s.gauge.ok()) Fault("GAUGE_UNPLUGGED", s.gauge.message);
  // Every new sample at the time it was taken: the filter, the rate, the
  // stale and stuck checks and the volume balance do not depend on when this
  // loop ran (a loaded machine delays the loop, not the gauge).
  std::vector<GaugeSample> fresh;
  for (const GaugeSample& g : s.height_samples)
    if (g.sequence > last_seq_) fresh.push_back(g);
  if (fresh.empty() && s.height && s.height->sequence != last_seq_) fresh.push_back(*s.height);
  if (fresh.empty()) return;
  std::vector<GaugeSample> chain;  // the sample before this batch, then the batch
  if (m_.have_height) chain.push_back(last_sample_);
  for (const GaugeSample& g : fresh) {
    chain.push_back(g);
    if (g.height_mm != h_last_distinct_) {
      h_last_distinct_ = g.height_mm;
      m_.t_height_changed_s = g.t_s;
    }
    h_hist_.emplace_back(g.t_s, g.height_mm);
    summary_.max_height_mm = std::max(summary_.max_height_mm, g.height_mm);
  }
  const GaugeSample& newest = fresh.back();
  last_seq_ = newest.sequence;
  last_sample_ = newest;
  m_.height_mm = newest.height_mm;
  m_.t_height_sample_s = newest.t_s;
  m_.have_height = true;
  m_.new_height = true;
  m_.volume_at_height_l = VolumeAt(newest.t_s);
  while (h_hist_.size() > 5 && h_hist_.front().first < newest.t_s - c_.control.filter_window_s) h_hist_.pop_front();
  m_.height_filtered_mm = Mean(h_hist_);
  double t_sum = 0.0;
  for (const auto& [t, h] : h_hist_) t_sum += t;
  m_.t_height_filtered_s = t_sum / h_hist_.size();
  m_.height_rate_mm_s = Slope(h_hist_);
  // The consecutive pair that the rise explains least (HEIGHT_JUMP).
  m_.step_dt_s = -1.0;
  double worst = -1e30;
  for (size_t i = 1; i < chain.size(); ++i) {
    // The longest the two can be apart: a line read late after a stall of
    // this process was sent before the stall, not just before the next one.
    const double dt = std::max(0.0, chain[i].t_s - chain[i - 1].t_earliest_s);
    const double excess = std::abs(chain[i].height_mm - chain[i - 1].height_mm) - std::abs(m_.height_rate_mm_s) * dt;
    if (excess > worst) {
      worst = excess;
      m_.step_from_mm = chain[i - 1].height_mm;
      m_.step_to_mm = chain[i].height_mm;
      m_.step_dt_s = dt;
    }
  }
}

SafetyContext Controller::Context() const {
  SafetyContext x;
  x.checks = state_ == State::kChecks;
  x.t_in_state_s = InState();
  x.stop_requested = o_.stop && o_.stop->load();
  x.pump_command_l_min = pump_cmd_;
  x.vent_commanded_open = vent_;
  x.t_vent_closed_s = t_vent_closed_;
  x.balance = state_ == State::kForm || state_ == State::kApproach || state_ == State::kHold || state_ == State::kSettle ||
              state_ == State::kRefit;
  // Both volume checks rest on the identified compliance.
  x.verify = (state_ == State::kForm || state_ == State::kApproach) && summary_.identification.compliance_identified;
  x.verify_volume_l = volume_entry_;
  x.verify_height_mm = h_entry_;
  x.verify_pressure_bar = p_entry_;
  x.t_verify_s = t_state_;
  return x;
}

void Controller::StartStroke(double goal, State s) {
  goal_ = goal;
  Enter(s);
  volume_entry_ = m_.volume_l;
  h_entry_ = m_.height_filtered_mm;
  p_entry_ = m_.pressure_bar;
}

// --- one step function per state ---

void Controller::StepChecks() {
  vent_ = true;
  inlet_ = false;
  pump_target_ = 0.0;
  if (!m_.plc_ok) return;
  if (std::abs(m_.pressure_bar) > c_.safety.zero_pressure_bar)
    return Fault("CHECK_PRESSURE", "pressure " + Fixed(m_.pressure_bar, 3) + " bar at the start: must be within safety.zero_pressure_bar = " +
                                       Fixed(c_.safety.zero_pressure_bar, 3) + " of zero (is the press vented?)");
  if (m_.has_vent_feedback && !m_.vent_feedback && InState() > c_.safety.vent_test_timeout_s)
    return Fault("VENT_TEST", "the vent valve did not report open within safety.vent_test_timeout_s");
  const double min_checks = m_.has_watchdog_echo ? c_.safety.watchdog_echo_timeout_s + 0.1 : 0.3;
  if (InState() >= std::max(min_checks, 0.5) && m_.have_height && m_.vent_feedback && m_.fault_word == 0.0) {
    purge_volume_start_ = m_.volume_l;
    pump_samples_.clear();
    t_next_fit_ = t_ + c_.identify.min_s;
    Enter(State::kPurge);
  }
}

// Purge air through the open vent with a step of the fill flow, and record
// the pump's response to it until it has settled: the identification.
void Controller::StepPurge() {
  vent_ = true;
  inlet_ = true;
  pump_target_ = c_.control.fill_flow_l_min;
  if (t_ < t_next_fit_ || m_.volume_l - purge_volume_start_ < c_.control.purge_volume_l) return;
  // Settled: the feedback has moved less than 1 % of the step over the last 0.5 s.
  // (on at least 10 samples: a starved loop has not seen the pump settle).
  double lo = 1e30, hi = -1e30;
  int n = 0;
  for (auto it = pump_samples_.rbegin(); it != pump_samples_.rend() && it->t_s >= t_ - 0.5; ++it, ++n) {
    lo = std::min(lo, it->feedback_l_min);
    hi = std::max(hi, it->feedback_l_min);
  }
  const bool settled = n >= 10 && hi - lo <= 0.01 * c_.control.fill_flow_l_min;
  if (settled || InState() >= c_.identify.max_s) FinishPumpIdentification();
  else t_next_fit_ = t_ + 0.1;
}

void Controller::FinishPumpIdentification() {
  const PumpIdentification id = IdentifyPump(pump_samples_, c_.control.max_flow_l_min, c_.identify);
  pump_ = id.model;
  summary_.identification.pump = id.model;
  Header("identified_pump_time_constant_s", Fixed(pump_.time_constant_s, 4));
  Header("identified_pump_dead_time_s", Fixed(pump_.dead_time_s, 4));
  Header("identified_pump_gain", Fixed(pump_.gain, 4));
  Header("identified_pump_max_flow_l_min", Fixed(pump_.max_flow_l_min, 2));
  Header("identified_pump_fit_rms_l_min", Fixed(pump_.rms_l_min, 3));
  if (o_.progress)
    o_.progress("identified pump: time constant " + Fixed(pump_.time_constant_s, 3) + " s, dead time " + Fixed(pump_.dead_time_s, 3) + " s, gain " +
                Fixed(pump_.gain, 3) + " (max flow " + Fixed(pump_.max_flow_l_min, 1) + " L/min, rms " + Fixed(pump_.rms_l_min, 2) + " L/min)");
  if (!id.problem.empty()) return Fault("IDENTIFY", "refusing to form: " + id.problem);
  monitor_.SetPumpModel(pump_);
  vent_ = false;
  t_vent_closed_ = t_;
  p_vent_closed_ = m_.pressure_bar;
  volume_fill_start_ = m_.volume_l;
  compliance_samples_.clear();
  Enter(State::kFill);
}

// The first stroke, from closing the vent until the pressure has risen by
// identify.compliance_pressure_bar: water unaccounted for by the dome against pressure.
void Controller::SampleCompliance() {
  if (compliance_done_ || !m_.new_height || !m_.plc_ok || t_ - t_vent_closed_ < 0.1) return;
  compliance_samples_.push_back({m_.pressure_bar, m_.volume_at_height_l - CapVolume(a_, m_.height_mm) / kMm3PerL});
  if (m_.pressure_bar < p_vent_closed_ + c_.identify.compliance_pressure_bar) {
    // Water enough for the model's dome at that pressure, and the pressure still short of it: air or a leak.
    // (twice the prior model's volume between the two pressures: the true material may be far off).
    const double p0 = std::max(0.0, p_vent_closed_) / 10.0, p1 = p0 + c_.identify.compliance_pressure_bar / 10.0;
    const double needed_l =
        (CapVolume(a_, model_.LoadingHeightAtPressure(p1)) - CapVolume(a_, model_.LoadingHeightAtPressure(p0))) / kMm3PerL;
    const double injected_l = m_.volume_l - volume_fill_start_;
    if (injected_l > 2.0 * needed_l + c_.identify.max_compliance_l_per_bar * c_.identify.compliance_pressure_bar + 0.5) {
      compliance_done_ = true;
      Fault("IDENTIFY", "refusing to form further: the pressure rose by only " + Fixed(m_.pressure_bar - p_vent_closed_, 3) + " bar after " +
                            Fixed(injected_l, 3) + " L with the vent closed (the model needs " + Fixed(needed_l, 3) + " L for " +
                            Fixed(c_.identify.compliance_pressure_bar, 3) + " bar, identify.compliance_pressure_bar): air under the sheet or a leak");
    }
    return;
  }
  compliance_done_ = true;
  const ComplianceFit fit = FitCompliance(compliance_samples_, c_.identify);
  auto& id = summary_.identification;
  id.compliance_identified = fit.problem.empty();
  id.compliance_l_per_bar = fit.compliance_l_per_bar;
  id.compliance_rms_l = fit.rms_l;
  id.compliance_samples = fit.samples;
  Header("identified_compliance_l_per_bar", Fixed(fit.compliance_l_per_bar, 5));
  Header("identified_compliance_rms_l", Fixed(fit.rms_l, 4));
  if (o_.progress)
    o_.progress("identified cavity compliance " + Fixed(fit.compliance_l_per_bar, 4) + " L/bar (rms " + Fixed(fit.rms_l, 3) + " L, " +
                std::to_string(fit.samples) + " samples)");
  if (!fit.problem.empty()) return Fault("IDENTIFY", "refusing to form further: " + fit.problem);
  monitor_.SetCompliance(fit.compliance_l_per_bar);
}

void Controller::StepFill() {
  vent_ = false;
  inlet_ = true;
  pump_target_ = c_.control.fill_flow_l_min;
  SampleCompliance();
  if (state_ == State::kFaulted) return;
  const double delivered = m_.volume_l - volume_fill_start_;
  const double limit_l = 3.0 * CapVolume(a_, 0.1 * c_.target_height_mm) / kMm3PerL + 1.0;
  if (m_.pressure_bar >= c_.control.contact_pressure_bar) {
    StartStroke(model_.LoadedHeightForUnloaded(c_.control.first_stop_fraction * c_.target_height_mm), State::kForm);
  } else if (delivered > limit_l) {
    Fault("FILL", "no pressure after " + Fixed(delivered, 3) + " L with the vent closed (vent stuck open or leak?)");
  }
}

// Water the pump still delivers once its command drops to zero: the flow now
// decays with the time constant (flow x tau), and the commands of the last
// dead time are still on their way (their integral, each command held from
// when it went out until the next: a late loop held its command longer).
double Controller::RunOnVolumeL() const {
  const double from = t_ - pump_.dead_time_s;
  double in_flight = 0.0;  // L/min x s
  double until = t_;
  for (auto it = recent_commands_.rbegin(); it != recent_commands_.rend() && until > from; ++it) {
    const double start = std::max(from, it->command_time());
    if (until > start) in_flight += it->command_l_min * (until - start);
    until = it->command_time();
  }
  return (std::max(0.0, m_.pump_feedback_l_min) * pump_.time_constant_s + in_flight) / 60.0;
}

double Controller::FlowForGoal() const {
  const auto& k = c_.control;
  const double h_f = m_.height_filtered_mm;
  const double remaining_l = std::max(0.0, CapVolume(a_, goal_) - CapVolume(a_, h_f)) / kMm3PerL;
  // A slow pump cannot decelerate faster than its lag: stretch the deceleration.
  const double decel = std::max(k.decel_time_s, k.decel_lag_factor * LagS());
  double flow = std::clamp(remaining_l / decel * 60.0, k.min_flow_l_min, k.max_flow_l_min);
  // Pressure-rate feed-forward: dp/dV of the model at the current state.
  const double eps_p = PlasticEstimate();
  const double h = std::max(h_f, 0.5);
  const double dp_dh = 10.0 * (model_.PressureMpa(h + 0.25, eps_p) - model_.PressureMpa(h, eps_p)) / 0.25;  // bar/mm
  const double dv_dh = std::numbers::pi * (a_ * a_ + h * h) / 2.0 / kMm3PerL;                               // L/mm
  double stiffness = dp_dh;
  if (last_unloaded_ >= 0.0 && h < loaded_max_ && loaded_max_ - last_unloaded_ > 0.05)
    stiffness = std::max(stiffness, 1.2 * p_loaded_ / (loaded_max_ - last_unloaded_));  // measured elastic line
  if (stiffness > 0.0) flow = std::min(flow, 0.5 * c_.safety.max_pressure_rate_bar_s / (stiffness / dv_dh) * 60.0);
  if (m_.pressure_rate_bar_s > 0.7 * c_.safety.max_pressure_rate_bar_s) flow = std::min(flow, pump_cmd_ * 0.7);
  if (m_.pressure_bar > 0.9 * p_limit_) flow = std::min(flow, 0.25 * k.max_flow_l_min);  // ease towards the limit
  // Should the host die now, the PLC's watchdog and the pump's lag let this
  // flow run on: keep what it adds below the target's loaded height + budget.
  const BulgeModel& mf = fitted_ ? *fitted_ : model_;
  const double h_budget = mf.LoadedHeightForUnloaded(c_.target_height_mm) + c_.safety.watchdog_overshoot_budget_mm;
  const double run_on_s = c_.safety.plc_watchdog_timeout_s + LagS();
  flow = std::min(flow, std::max(0.0, h_budget - h_f) * dv_dh / run_on_s * 60.0);
  return std::max(flow, k.min_flow_l_min);
}

void Controller::StepStroke() {
  const auto& k = c_.control;
  vent_ = false;
  inlet_ = true;
  SampleCompliance();
  if (state_ == State::kFaulted) return;
  const double h_f = m_.height_filtered_mm;
  if (h_f > loaded_max_ + 0.05 && m_.pressure_bar > 0.0) loading_samples_.push_back({h_f, m_.pressure_bar});
  if (state_ == State::kForm && goal_ - h_f < k.approach_band_mm) Enter(State::kApproach);  // the same stroke goes on
  // Volume the model says is needed (plus allowance): never command more.
  const double allowed_l = (CapVolume(a_, goal_) - CapVolume(a_, h_entry_)) / kMm3PerL * (1.0 + k.volume_allowance) + 0.5 +
                           monitor_.compliance_l_per_bar() * p_limit_;
  // Stop ahead by what still arrives after the stop: the rise since the
  // filtered height was measured (the age of its samples now, whether the
  // gauge or this loop was late), one loop and a margin at the present rise,
  // and, without an inlet valve to cut the flow, the water the pump still
  // delivers (RunOnVolume).
  const double age = std::max(0.0, t_ - m_.t_height_filtered_s);
  const double lead = m_.height_rate_mm_s * (age + period_ + k.stop_ahead_s);
  const double dv_dh = std::numbers::pi * (a_ * a_ + h_f * h_f) / 2.0;  // mm^3/mm
  const double run_on = c_.map.Has("inlet_valve") ? 0.0 : RunOnVolumeL() * kMm3PerL / dv_dh;
  if (h_f + std::max(0.0, lead) + run_on >= goal_) {
    pump_target_ = pump_cmd_ = 0.0;
    loaded_max_ = std::max(loaded_max_, h_f);
    Enter(State::kHold);
  } else if (m_.volume_l - volume_entry_ > allowed_l) {
    pump_target_ = pump_cmd_ = 0.0;
    summary_.notes += "volume cap reached before the height goal; ";
    loaded_max_ = std::max(loaded_max_, h_f);
    Enter(State::kHold);
  } else {
    pump_target_ = FlowForGoal();
  }
}

void Controller::StepHold() {
  const auto& k = c_.control;
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = false;
  loaded_max_ = std::max(loaded_max_, m_.height_filtered_mm);
  // Without an inlet valve the pump runs on for its lag after the stop: hold at least that long.
  const double hold = c_.map.Has("inlet_valve") ? k.hold_s : std::max(k.hold_s, LagS() + 0.2);
  if (InState() >= hold - 0.2) {
    avg_h_.Add(m_.height_mm);
    avg_p_.Add(m_.pressure_bar);
  }
  if (InState() >= hold && avg_h_.n > 0) {
    summary_.loaded_heights_mm.push_back(avg_h_.mean());
    p_loaded_ = avg_p_.mean();
    loaded_max_ = std::max(loaded_max_, avg_h_.mean());
    Enter(State::kUnload);
  }
}

void Controller::StepUnload() {
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = true;
  if (m_.pressure_bar <= c_.control.unload_pressure_bar) {
    vent_ = false;
    t_vent_closed_ = t_;
    Enter(State::kSettle);
  }
}

void Controller::StepSettle() {
  const auto& k = c_.control;
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = false;
  if (InState() >= k.settle_s) {
    avg_h_.Add(m_.height_mm);
    avg_p_.Add(m_.pressure_bar);
  }
  if (InState() >= k.settle_s + 0.25) AfterUnload();
}

void Controller::StepRefit() {
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = false;
  if (!fit_.valid()) return Decide();
  // In simulated time the loop waits for the fit in place: the run does not
  // depend on how fast the machine is.
  if (!hw_.RealTime() || fit_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    try {
      FinishFit(fit_.get());
    } catch (const std::exception& e) {
      summary_.notes += std::string("refit skipped: ") + e.what() + "; ";
      Decide();
    }
  }
}

void Controller::StepVent() {
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = true;
  if (summary_.vent_commanded_t_s < 0.0) summary_.vent_commanded_t_s = t_;
  if (m_.plc_ok && m_.pressure_bar < c_.control.vented_pressure_bar && InState() > 0.3) {
    summary_.vent_confirmed_t_s = t_;
    Enter(State::kMeasure);
  }
}

void Controller::StepMeasure() {
  pump_target_ = pump_cmd_ = 0.0;
  inlet_ = false;
  vent_ = true;
  avg_h_.Add(m_.height_mm);
  if (InState() >= c_.control.measure_s) {
    summary_.final_height_mm = avg_h_.mean();
    Enter(State::kDone);
  }
}

// Vent commanded; confirmed by the vent feedback or by the pressure at zero.
void Controller::StepFaulted() {
  pump_target_ = pump_cmd_ = 0.0;
  vent_ = true;
  inlet_ = false;
  if (summary_.vent_confirmed_t_s >= 0.0 || !m_.plc_ok) return;
  // A reading outside the transducer's plausible range (a broken wire) confirms nothing.
  const RegisterSpec& ps = c_.map.Get("pressure");
  const bool pressure_zero = m_.pressure_bar >= ps.valid_min && m_.pressure_bar <= c_.safety.zero_pressure_bar;
  if ((m_.has_vent_feedback && m_.vent_feedback) || pressure_zero) summary_.vent_confirmed_t_s = t_;
}

void Controller::Step() {
  switch (state_) {
    case State::kChecks: return StepChecks();
    case State::kPurge: return StepPurge();
    case State::kFill: return StepFill();
    case State::kForm:
    case State::kApproach: return StepStroke();
    case State::kHold: return StepHold();
    case State::kUnload: return StepUnload();
    case State::kSettle: return StepSettle();
    case State::kRefit: return StepRefit();
    case State::kVent: return StepVent();
    case State::kMeasure: return StepMeasure();
    case State::kDone:
      pump_target_ = pump_cmd_ = 0.0;
      vent_ = true;
      inlet_ = false;
      return;
    case State::kFaulted: return StepFaulted();
  }
}

void Controller::AfterUnload() {
  const double h_raw = avg_h_.mean();
  const double p_u = std::max(0.0, avg_p_.mean());
  const BulgeModel& m = fitted_ ? *fitted_ : model_;
  const double eps_p = m.PlasticStrainAfterLoading(PoleStrain(a_, loaded_max_));
  const double h0 = h_raw - (m.HeightAtPressure(p_u / 10.0, eps_p) - m.HeightAtPressure(0.0, eps_p));
  summary_.unloaded_raw_mm.push_back(h_raw);
  summary_.unloaded_heights_mm.push_back(h0);
  last_unloaded_ = h0;
  Enter(State::kRefit);
  if (summary_.unloaded_heights_mm.size() == 1) {
    summary_.springback_mm = summary_.loaded_heights_mm.back() - h0;
    // The refit takes longer than one period: beside the loop in wall time
    // (the press waits, closed and unloaded), in place in simulated time.
    const std::vector<BulgeSample> samples = loading_samples_;
    const Material prior = c_.material;
    const Sheet sheet = c_.sheet();
    fit_ = std::async(hw_.RealTime() ? std::launch::async : std::launch::deferred,
                      [samples, prior, sheet] { return FitSwift(samples, prior, sheet); });
  }
}

void Controller::Decide() {
  const auto& k = c_.control;
  const double target = c_.target_height_mm;
  const double h0 = last_unloaded_;
  const BulgeModel& mf = fitted_ ? *fitted_ : model_;
  offset_ = h0 - mf.UnloadedHeight(loaded_max_);
  const double gap = target - h0;
  if (o_.progress)
    o_.progress("unloaded height " + Fixed(h0, 3) + " mm (loaded " + Fixed(loaded_max_, 3) + " mm, gap " + Fixed(gap, 3) + " mm)");
  if (gap <= k.tolerance_mm) return Enter(State::kVent);
  if (summary_.steps >= k.max_steps) {
    summary_.notes += "stopped after control.max_steps re-approach steps short of the target; ";
    return Enter(State::kVent);
  }
  double goal = mf.LoadedHeightForUnloaded(target - k.margin_mm - offset_);
  if (goal <= loaded_max_ + 0.02) goal = loaded_max_ + std::max(0.02, 0.5 * (gap - k.margin_mm));
  ++summary_.steps;
  StartStroke(goal, State::kApproach);
}

void Controller::FinishFit(SwiftFitSummary fit) {
  fitted_.emplace(fit.material, c_.sheet());
  summary_.fitted = true;
  summary_.fitted_material = fit.material;
  if (o_.progress)
    o_.progress("refit: K = " + Fixed(fit.material.k_mpa, 1) + " MPa, eps0 = " + Fixed(fit.material.eps0, 5) + ", n = " + Fixed(fit.material.n, 4) +
                " (rms " + Fixed(fit.rms_before_bar, 3) + " -> " + Fixed(fit.rms_after_bar, 3) + " bar)");
  Decide();
}

void Controller::Slew() {
  // Slew limit on increases; stopping is immediate.
  const double max_step = c_.safety.pump_slew_l_min_per_s * period_;
  if (pump_target_ > pump_cmd_) pump_cmd_ = std::min(pump_target_, pump_cmd_ + max_step);
  else pump_cmd_ = pump_target_;
  pump_cmd_ = std::clamp(pump_cmd_, 0.0, c_.control.max_flow_l_min);
}

void Controller::Write() {
  ++watchdog_;
  // Valves are written on change, and again when the vent feedback disagrees
  // with the command for 0.2 s (a PLC that restarted or dropped a write).
  if (!m_.has_vent_feedback || m_.vent_feedback == vent_) t_vent_agree_ = t_;
  const bool refresh = t_ - t_vent_agree_ > 0.2 && ++coil_refresh_ % 10 == 0;
  const bool faulted = state_ == State::kFaulted;
  PressCommand cmd;
  cmd.pump_l_min = pump_cmd_;
  cmd.vent_open = vent_;
  cmd.inlet_open = inlet_;
  cmd.watchdog = watchdog_;
  cmd.write_vent = !wrote_ || vent_ != vent_written_ || refresh || faulted;
  cmd.write_inlet = !wrote_ || inlet_ != inlet_written_ || refresh || faulted;
  if (!vent_ && vent_written_) t_vent_closed_ = t_;
  // The pump model runs from when the command went out, not from the read
  // that started this loop.
  t_written_ = hw_.Now();
  const IoStatus st = hw_.Write(cmd);
  if (st.ok()) {
    wrote_ = true;
    vent_written_ = vent_;
    inlet_written_ = inlet_;
    monitor_.OnWrite(t_written_, pump_cmd_);
  } else if (!faulted) {
    Fault(ModbusFaultCode(st.error), st.message);
    PressCommand vent;
    vent.watchdog = ++watchdog_;
    hw_.Write(vent);
  }
}

void Controller::Log() {
  LogRow r;
  r.t_s = t_;
  r.utc = UtcNow();
  r.state = Name(state_);
  r.pressure_bar = m_.pressure_bar;
  r.height_mm = m_.height_mm;
  r.volume_l = m_.volume_l;
  r.pump_command_l_min = pump_cmd_;
  r.pump_feedback_l_min = m_.pump_feedback_l_min;
  r.vent_command = vent_;
  r.vent_feedback = m_.vent_feedback;
  r.inlet_command = inlet_;
  r.model_pressure_bar = 10.0 * model_.PressureMpa(std::max(0.0, m_.height_mm), PlasticEstimate());
  r.goal_mm = goal_;
  r.fault = row_fault_;
  row_fault_.clear();
  log_.Append(r);
  if (o_.on_row) o_.on_row(r);
  rows_.push_back(r);
}

// run.csv, headed by what a person reading it later needs: the
// configuration, the hardware and the priors the run started from.
void Controller::OpenRunLog() {
  log_.Open(o_.out_dir / "run.csv",
            {{"started_utc", UtcNow()},
             {"config_file", c_.source.string()},
             {"config", nlohmann::json::parse(c_.text, nullptr, false).dump()},
             {"modbus", c_.modbus.url},
             {"gauge", c_.GaugeName()},
             {"hardware", hw_.Describe()},
             {"material", nlohmann::json::parse(MaterialToJson(c_.material)).dump()},
             {"die_diameter_mm", std::to_string(c_.die_diameter_mm)},
             {"sheet_thickness_mm", std::to_string(c_.thickness_mm)},
             {"target_height_mm", std::to_string(c_.target_height_mm)},
             {"rate_hz", std::to_string(c_.control.rate_hz)},
             {"pressure_limit_bar", std::to_string(p_limit_)},
             {"plc_watchdog_timeout_s", Fixed(c_.safety.plc_watchdog_timeout_s, 3)},
             {"prior_pump_time_constant_s", Fixed(c_.control.pump_time_constant_s, 4)},
             {"prior_compliance_l_per_bar", Fixed(monitor_.compliance_l_per_bar(), 5)}});
}

// What the operator must be told when a fault's vent was never confirmed.
std::string Controller::VentNotConfirmedMessage() const {
  std::ostringstream s;
  s << "FAULT \xe2\x80\x94 VENT NOT CONFIRMED: " << summary_.faults[0].code << " at t=" << Fixed(t_fault_, 3) << " s ("
    << summary_.faults[0].message << "); the vent was commanded at t=" << Fixed(summary_.vent_commanded_t_s, 3) << " s but for "
    << Fixed(c_.safety.vent_confirm_timeout_s, 3) << " s (safety.vent_confirm_timeout_s) neither the vent feedback read open nor the pressure read zero";
  if (have_last_)
    s << "; last good PLC read at t=" << Fixed(last_.t_s, 3) << " s: pressure " << Fixed(last_.pressure_bar, 3) << " bar, vent feedback "
      << (last_.has_vent_feedback ? (last_.vent_feedback ? "open" : "closed") : "absent") << ", pump feedback "
      << Fixed(last_.pump_feedback_l_min, 1) << " L/min";
  else
    s << "; the PLC never answered";
  if (m_.have_height) s << "; last height " << Fixed(m_.height_mm, 3) << " mm at t=" << Fixed(m_.t_height_sample_s, 3) << " s";
  s << ". The PLC's watchdog (safety.plc_watchdog_timeout_s = " << Fixed(c_.safety.plc_watchdog_timeout_s, 3)
    << " s) must have vented the press: check it before anyone goes near";
  return s.str();
}

// Closes the log and the hardware, then writes summary.json and the plot.
void Controller::FinishRun() {
  log_.Close();
  hw_.Close();
  summary_.state = state_ == State::kDone ? "done" : "faulted";
  summary_.loop = stats_.Summarize();
  summary_.duration_s = t_;
  summary_.modbus_transactions = hw_.transactions();
  summary_.modbus_failures = hw_.failures();
  WriteTextAtomically(o_.out_dir / "summary.json", summary_.ToJson());
  if (o_.write_plot) {
    try {
      WriteRunPlot(o_.out_dir / "run.png", rows_, model_, fitted_ ? &*fitted_ : nullptr, c_.target_height_mm);
    } catch (const std::exception& e) {
      if (o_.progress) o_.progress(std::string("plot not written: ") + e.what());
    }
  }
}

RunSummary Controller::Run() {
  std::filesystem::create_directories(o_.out_dir);
  summary_.target_height_mm = c_.target_height_mm;
  summary_.pressure_limit_bar = p_limit_;
  summary_.hardware = hw_.Describe();
  OpenRunLog();
  // Optional real-time scheduling of this (the I/O) thread, restored at the end.
  int old_policy = 0;
  sched_param old_param{};
  pthread_getschedparam(pthread_self(), &old_policy, &old_param);
  bool locked = false;
  // The gauge reader's thread, started by Open() below, inherits the policy.
  if (c_.control.realtime_priority > 0 && hw_.RealTime()) {
    sched_param rt{};
    rt.sched_priority = c_.control.realtime_priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt) != 0)
      summary_.notes += "control.realtime_priority: SCHED_FIFO not permitted, normal scheduling; ";
    // Page faults on evicted code or data stall a loop for as long as the disk takes.
    locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!locked) summary_.notes += "control.realtime_priority: mlockall not permitted; ";
  }
  const IoStatus opened = hw_.Open();
  if (!opened.ok()) Fault(opened.error == IoError::kUnplugged ? "GAUGE_UNPLUGGED" : "MODBUS_CONNECTION", opened.message);
  double next = hw_.Now();
  while (true) {
    t_ = hw_.Now();
    stats_.Tick(t_);
    const PressState s = hw_.Read();
    t_ = std::max(t_, s.t_s);
    Estimate(s);
    Step();
    Slew();
    if (state_ != State::kFaulted && state_ != State::kDone) {
      if (auto f = monitor_.Check(m_, Context())) Fault(f->code, f->message);
    }
    Write();
    if (state_ == State::kPurge) pump_samples_.push_back({t_, pump_cmd_, m_.pump_feedback_l_min, t_written_});
    recent_commands_.push_back({t_, pump_cmd_, m_.pump_feedback_l_min, t_written_});
    while (recent_commands_.size() > 2 && recent_commands_.front().t_s < t_ - pump_.dead_time_s - 1.0) recent_commands_.pop_front();
    Log();
    if (o_.progress && t_ - t_last_progress_ >= o_.progress_interval_s) {
      t_last_progress_ = t_;
      char b[200];
      std::snprintf(b, sizeof(b), "[%-8s] t=%6.2f s  p=%6.3f bar  h=%8.3f mm  goal=%8.3f mm  pump=%6.1f L/min", Name(state_), t_,
                    m_.pressure_bar, m_.height_mm, goal_, pump_cmd_);
      o_.progress(b);
    }
    if (state_ == State::kDone) break;
    if (state_ == State::kFaulted) {
      const double since = hw_.Now() - t_fault_;
      if (summary_.vent_confirmed() && since >= c_.safety.fault_vent_hold_s) break;
      if (!summary_.vent_confirmed() && since >= c_.safety.vent_confirm_timeout_s) break;
    }
    // Overrun (the loop or the machine stalled): restart the schedule one
    // period from now rather than catching up with a burst of loops.
    next += period_;
    const double now = hw_.Now();
    if (now > next) next = now + period_;
    hw_.WaitUntil(next);
  }
  pthread_setschedparam(pthread_self(), old_policy, &old_param);
  if (locked) munlockall();  // what the process does next (a scan, a studio) need not stay in memory
  if (state_ == State::kFaulted && !summary_.vent_confirmed())
    summary_.vent_not_confirmed = VentNotConfirmedMessage();  // the caller says it (`press run` on stderr, whatever --quiet)
  FinishRun();
  return summary_;
}

void CheckLatch(const RunOptions& options) {
  if (options.out_dir.empty()) throw Error("press run: --out DIR is required");
  const auto previous = options.out_dir / "summary.json";
  if (options.reset || !std::filesystem::exists(previous)) return;
  std::ifstream in(previous);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_discarded() && j.is_object() && j.value("state", "") == "faulted") {
    std::string cause = "?";
    if (j.contains("faults") && j["faults"].is_array() && !j["faults"].empty()) cause = j["faults"][0].value("code", "?");
    throw Error(previous.string() + ": the last run in this folder faulted (" + cause +
                ") and is latched; inspect the press and run.csv, then reset (anamorph press run --reset)");
  }
}

}  // namespace

RunSummary RunPress(const PressConfig& config, const RunOptions& options, PressHardware& hardware) {
  config.Check();
  CheckWatchdogBudget(config);
  CheckLatch(options);
  Controller controller(config, options, hardware);
  return controller.Run();
}

RunSummary RunPress(const PressConfig& config, const RunOptions& options) {
  config.Check();
  CheckWatchdogBudget(config);
  CheckLatch(options);
  ModbusPressHardware hardware(config);
  Controller controller(config, options, hardware);
  return controller.Run();
}

}  // namespace anamorph::press
