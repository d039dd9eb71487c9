#include "anamorph/press/controller.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/gauge_reader.h"
#include "anamorph/press/loop_stats.h"
#include "anamorph/press/modbus_client.h"
#include "anamorph/press/plc_io.h"
#include "anamorph/press/run_log.h"
#include "anamorph/press/run_plot.h"
#include "anamorph/press/swift_fit.h"

namespace anamorph::press {

std::string RunSummary::ToJson() const {
  nlohmann::json f = nlohmann::json::array();
  for (const auto& x : faults) f.push_back({{"code", x.code}, {"message", x.message}, {"t_s", x.t_s}});
  nlohmann::json j = {{"target_height_mm", target_height_mm},
                      {"final_height_mm", final_height_mm >= 0.0 ? nlohmann::json(final_height_mm) : nlohmann::json(nullptr)},
                      {"max_height_mm", max_height_mm},
                      {"peak_pressure_bar", peak_pressure_bar},
                      {"state", state},
                      {"faults", f},
                      {"loop_rate_hz", loop_rate_hz},
                      {"loop_period_p50_ms", loop_period_p50_ms},
                      {"loop_period_p99_ms", loop_period_p99_ms},
                      {"loop_period_max_ms", loop_period_max_ms},
                      {"loops", loops},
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

constexpr double kMm3PerL = 1e6;

enum class State { kChecks, kFill, kForm, kApproach, kHold, kUnload, kVent, kDone, kFaulted };

const char* Name(State s) {
  switch (s) {
    case State::kChecks: return "checks";
    case State::kFill: return "fill";
    case State::kForm: return "form";
    case State::kApproach: return "approach";
    case State::kHold: return "hold";
    case State::kUnload: return "unload";
    case State::kVent: return "vent";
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
  double sum = 0, sum2 = 0;
  long n = 0;
  void Add(double v) { sum += v; sum2 += v * v; ++n; }
  double mean() const { return n ? sum / n : 0.0; }
  void Reset() { *this = Average{}; }
};

class Controller {
 public:
  Controller(const PressConfig& c, const RunOptions& o)
      : c_(c), o_(o), model_(c.material, c.sheet()), a_(c.sheet().die_radius_mm), client_(c.modbus), io_(c.map, client_) {
    period_ = 1.0 / c_.control.rate_hz;
    p_limit_ = std::min(c_.safety.max_pressure_bar, (1.0 - c_.safety.instability_margin) * 10.0 * model_.InstabilityPressureMpa());
    for (const auto& [name, spec] : c_.map.registers) {
      if (spec.type == RegisterType::kCoil || spec.type == RegisterType::kHolding) {
        if (name != "pump_feedback" && name != "pressure" && name != "volume" && name != "fault_word" &&
            name != "watchdog_echo" && name != "height")
          continue;
      }
      if (name == "height" && c_.gauge.source != "modbus") continue;
      read_names_.push_back(name);
    }
    if (c_.gauge.source == "serial") gauge_ = std::make_unique<GaugeReader>(c_.gauge);
    if (!o_.progress && !o_.quiet) o_.progress = [](const std::string& s) { std::cerr << s << "\n"; };
  }

  RunSummary Run();

 private:
  double Now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  void Fault(const std::string& code, const std::string& message);
  void Enter(State s) { state_ = s; t_state_ = t_; sub_ = 0; avg_h_.Reset(); avg_p_.Reset(); }
  void ReadInputs();
  void SafetyChecks();
  void StepStateMachine();
  void WriteOutputs();
  void Log();
  void StartApproach(double goal, State s);
  void AfterUnload();
  void Decide();
  void FinishFit();
  double PlasticEstimate() const { return model_.PlasticStrainAfterLoading(PoleStrain(a_, loaded_max_)); }
  double FlowForGoal();

  PressConfig c_;
  RunOptions o_;
  BulgeModel model_;
  std::optional<BulgeModel> fitted_;
  double a_;
  ModbusClient client_;
  PlcIo io_;
  std::unique_ptr<GaugeReader> gauge_;
  RunLog log_;
  RunSummary summary_;
  std::vector<std::string> read_names_;
  std::vector<LogRow> rows_;

  std::chrono::steady_clock::time_point t0_;
  double period_ = 0.02;
  double p_limit_ = 0.0;
  double t_ = 0.0;
  State state_ = State::kChecks;
  double t_state_ = 0.0;
  int sub_ = 0;
  double t_sub_ = 0.0;
  double t_fault_ = -1.0;
  std::string row_fault_;

  // inputs
  bool io_ok_ = false;
  std::map<std::string, double> values_;
  double p_ = 0.0, p_rate_ = 0.0, pump_fb_ = 0.0, volume_ = 0.0, volume_integrated_ = 0.0;
  bool vent_fb_ = false;
  double h_ = 0.0, h_filtered_ = 0.0, h_rate_ = 0.0, h_prev_sample_ = 0.0;
  bool have_h_ = false;
  long last_seq_ = 0;
  double t_h_sample_ = -1.0;
  double t_h_changed_ = 0.0;
  double h_last_distinct_ = 1e30;
  std::deque<std::pair<double, double>> p_hist_, h_hist_;
  double t_echo_ = 0.0;
  double last_echo_ = -1.0;
  double pump_expected_ = 0.0;
  double t_pump_ok_ = 0.0;
  double t_vent_closed_ = 0.0;

  // outputs
  double pump_target_ = 0.0, pump_cmd_ = 0.0;
  bool vent_ = true, inlet_ = false;
  bool vent_written_ = false, inlet_written_ = false;
  int coil_refresh_ = 0;
  double t_vent_agree_ = 0.0;
  std::uint16_t watchdog_ = 0;

  // forming
  double goal_ = 0.0;
  double volume_entry_ = 0.0, h_entry_ = 0.0, p_entry_ = 0.0, t_verify_bad_ = -1.0;
  double volume_fill_start_ = 0.0;
  double loaded_max_ = 0.0;
  double p_loaded_ = 0.0;
  Average avg_h_, avg_p_;
  std::vector<BulgeSample> loading_samples_;
  double offset_ = 0.0;  // measured minus model unloaded height
  double last_unloaded_ = -1.0;
  std::future<SwiftFitSummary> fit_;
  double t_last_progress_ = -1e9;
  LoopStats stats_;
};

void Controller::Fault(const std::string& code, const std::string& message) {
  if (state_ == State::kFaulted) return;
  summary_.faults.push_back({code, message, t_});
  row_fault_ = code;
  if (o_.progress) o_.progress("FAULT " + code + " at t=" + std::to_string(t_) + " s: " + message + " -> venting");
  Enter(State::kFaulted);
  t_fault_ = t_;
  client_.SetRetries(0);  // the fault path stays within one timeout per write
  pump_target_ = pump_cmd_ = 0.0;
  vent_ = true;
  inlet_ = false;
}

void Controller::ReadInputs() {
  IoStatus st = io_.Read(read_names_, values_);
  io_ok_ = st.ok();
  if (!st.ok()) {
    Fault(ModbusFaultCode(st.error), st.message);
  } else {
    p_ = values_["pressure"];
    pump_fb_ = values_["pump_feedback"];
    vent_fb_ = c_.map.Has("vent_valve_feedback") ? values_["vent_valve_feedback"] != 0.0 : vent_;
    p_hist_.emplace_back(t_, p_);
    // Rate over the last 0.1 s (at least 5 samples spanning 60 ms, so a stall
    // followed by two close samples does not turn noise into a rate).
    while (p_hist_.size() > 5 && p_hist_.front().first < t_ - std::max(0.1, 4.0 * period_)) p_hist_.pop_front();
    p_rate_ = p_hist_.size() >= 3 && p_hist_.back().first - p_hist_.front().first >= 0.06 ? Slope(p_hist_) : 0.0;
    if (p_ > summary_.peak_pressure_bar) summary_.peak_pressure_bar = p_;
  }
  volume_integrated_ += pump_fb_ / 60.0 * period_;
  volume_ = c_.map.Has("volume") && io_ok_ ? values_["volume"] : volume_integrated_;
  // Height.
  std::optional<GaugeSample> sample;
  if (gauge_) {
    IoStatus g = gauge_->Poll(t_);
    if (!g.ok()) Fault("GAUGE_UNPLUGGED", g.message);
    sample = gauge_->latest();
  } else if (io_ok_) {
    sample = GaugeSample{values_["height"], t_, ++last_seq_ + 1000000};
  }
  if (sample && sample->sequence != last_seq_) {
    // A jump beyond what the current rise explains (a late sample after a stall is not a jump).
    const double allowed = c_.safety.max_height_jump_mm + std::abs(h_rate_) * std::max(0.0, sample->t_s - t_h_sample_);
    if (have_h_ && std::abs(sample->height_mm - h_prev_sample_) > allowed && state_ != State::kFaulted)
      Fault("HEIGHT_JUMP", "dome height jumped from " + std::to_string(h_prev_sample_) + " to " +
                               std::to_string(sample->height_mm) + " mm between two gauge samples (burst or slipped sheet?)");
    last_seq_ = sample->sequence;
    h_prev_sample_ = h_ = sample->height_mm;
    t_h_sample_ = sample->t_s;
    have_h_ = true;
    if (h_ != h_last_distinct_) {
      h_last_distinct_ = h_;
      t_h_changed_ = t_;
    }
    h_hist_.emplace_back(t_, h_);
    while (h_hist_.size() > 5 && h_hist_.front().first < t_ - 0.1) h_hist_.pop_front();
    h_filtered_ = Mean(h_hist_);
    h_rate_ = Slope(h_hist_);
    summary_.max_height_mm = std::max(summary_.max_height_mm, h_);
  }
  if (c_.map.Has("watchdog_echo") && io_ok_) {
    const double e = values_["watchdog_echo"];
    if (e != last_echo_) {
      last_echo_ = e;
      t_echo_ = t_;
    }
  }
}

void Controller::SafetyChecks() {
  if (state_ == State::kFaulted || state_ == State::kDone) return;
  const auto& s = c_.safety;
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.3f", v);
    return std::string(b);
  };
  if (o_.stop && o_.stop->load()) return Fault("STOPPED", "operator stop (SIGINT/SIGTERM)");
  if (t_ > s.max_run_time_s) return Fault("RUN_TIME", "run time " + fmt(t_) + " s exceeds safety.max_run_time_s = " + fmt(s.max_run_time_s));
  if (io_ok_) {
    const RegisterSpec& ps = c_.map.Get("pressure");
    if (p_ < ps.valid_min || p_ > ps.valid_max)
      return Fault("SENSOR_RANGE", "pressure reading " + fmt(p_) + " bar outside the plausible range [" + fmt(ps.valid_min) + ", " +
                                       fmt(ps.valid_max) + "] (broken 4-20 mA wire?)");
    // A PLC whose watchdog tripped after the last run clears its bit once the
    // host refreshes again: the checks give it half a second.
    const double fw = values_["fault_word"];
    const bool grace = state_ == State::kChecks && t_ - t_state_ < 0.5;
    if (fw != 0.0 && !grace) return Fault("PLC_FAULT", "PLC fault word = " + fmt(fw) + " (bit 0: PLC watchdog vented the press)");
    if (p_ >= p_limit_ || p_ + std::max(0.0, p_rate_) * (period_ + c_.modbus.timeout_ms / 1000.0) >= p_limit_)
      return Fault("MAX_PRESSURE", "pressure " + fmt(p_) + " bar rising at " + fmt(p_rate_) + " bar/s reaches the limit " +
                                       fmt(p_limit_) + " bar (min of safety.max_pressure_bar and the model's instability pressure less the margin)");
    if (p_rate_ > s.max_pressure_rate_bar_s)
      return Fault("PRESSURE_RATE", "pressure rising at " + fmt(p_rate_) + " bar/s > safety.max_pressure_rate_bar_s = " + fmt(s.max_pressure_rate_bar_s));
    if (!vent_ && !vent_fb_ && t_ - t_vent_closed_ > 0.25 && p_rate_ < -s.max_pressure_drop_bar_s)
      return Fault("PRESSURE_DROP", "pressure falling at " + fmt(-p_rate_) + " bar/s with the vent closed (burst or leak)");
    if (c_.map.Has("watchdog_echo") && t_ - t_echo_ > s.watchdog_echo_timeout_s && t_ > s.watchdog_echo_timeout_s)
      return Fault("WATCHDOG", "the PLC has not echoed the watchdog for " + fmt(t_ - t_echo_) + " s: its watchdog is not working");
    // Pump feedback against the expected first-order response of the command.
    pump_expected_ += (pump_cmd_ - pump_expected_) * (1.0 - std::exp(-period_ / 0.1));
    const double tol = std::max(s.pump_feedback_tolerance_l_min, 0.1 * std::abs(pump_expected_));
    if (std::abs(pump_fb_ - pump_expected_) <= tol) t_pump_ok_ = t_;
    if (t_ - t_pump_ok_ > s.pump_feedback_time_s)
      return Fault("PUMP_FEEDBACK", "pump feedback " + fmt(pump_fb_) + " L/min does not follow the command " + fmt(pump_cmd_) +
                                        " L/min (stuck pump?)");
  }
  if (!have_h_) {
    if (t_ > std::max(1.0, 4.0 * s.gauge_max_age_ms / 1000.0)) return Fault("GAUGE_STALE", "no reading from the height gauge since the start");
  } else {
    if ((t_ - t_h_sample_) * 1000.0 > s.gauge_max_age_ms)
      return Fault("GAUGE_STALE", "last height reading is " + fmt((t_ - t_h_sample_) * 1000.0) + " ms old > safety.gauge_max_age_ms = " +
                                      fmt(s.gauge_max_age_ms));
    if (h_ < c_.gauge.min_mm || h_ > c_.gauge.max_mm)
      return Fault("SENSOR_RANGE", "height reading " + fmt(h_) + " mm outside the gauge range [" + fmt(c_.gauge.min_mm) + ", " + fmt(c_.gauge.max_mm) + "]");
    if (pump_cmd_ > c_.control.min_flow_l_min && t_ - t_h_changed_ > s.gauge_stuck_s)
      return Fault("GAUGE_STUCK", "height reading stuck at " + fmt(h_) + " mm for " + fmt(t_ - t_h_changed_) + " s while pumping");
  }
  if ((state_ == State::kForm || state_ == State::kApproach) && t_ - t_state_ > 0.3) {
    const double injected = (volume_ - volume_entry_) * kMm3PerL;
    const double compress = c_.cavity_volume_l * kMm3PerL * (p_ - p_entry_) / 10.0 / 2200.0;
    const double expected = CapVolume(a_, h_filtered_) - CapVolume(a_, h_entry_) + compress;
    const double excess = injected - expected;
    if (excess > (s.verify_tolerance_l + s.verify_fraction * std::abs(expected) / kMm3PerL) * kMm3PerL) {
      if (t_verify_bad_ < 0) t_verify_bad_ = t_;
      if (t_ - t_verify_bad_ >= s.verify_time_s)
        return Fault("VERIFY", "height " + fmt(h_filtered_) + " mm is not rising as expected: " + fmt(injected / kMm3PerL) +
                                   " L injected, the dome holds " + fmt(expected / kMm3PerL) + " L (leak?)");
    } else {
      t_verify_bad_ = -1.0;
    }
  }
}

double Controller::FlowForGoal() {
  const auto& k = c_.control;
  const double remaining_l = std::max(0.0, CapVolume(a_, goal_) - CapVolume(a_, h_filtered_)) / kMm3PerL;
  double flow = std::clamp(remaining_l / k.decel_time_s * 60.0, k.min_flow_l_min, k.max_flow_l_min);
  // Pressure-rate feed-forward: dp/dV of the model at the current state.
  const double eps_p = PlasticEstimate();
  const double h = std::max(h_filtered_, 0.5);
  const double dp_dh = 10.0 * (model_.PressureMpa(h + 0.25, eps_p) - model_.PressureMpa(h, eps_p)) / 0.25;  // bar/mm
  const double dv_dh = std::numbers::pi * (a_ * a_ + h * h) / 2.0 / kMm3PerL;                               // L/mm
  double stiffness = dp_dh;
  if (last_unloaded_ >= 0.0 && h < loaded_max_ && loaded_max_ - last_unloaded_ > 0.05)
    stiffness = std::max(stiffness, 1.2 * p_loaded_ / (loaded_max_ - last_unloaded_));  // measured elastic line
  if (stiffness > 0.0) flow = std::min(flow, 0.5 * c_.safety.max_pressure_rate_bar_s / (stiffness / dv_dh) * 60.0);
  if (p_rate_ > 0.7 * c_.safety.max_pressure_rate_bar_s) flow = std::min(flow, pump_cmd_ * 0.7);
  if (p_ > 0.9 * p_limit_) flow = std::min(flow, 0.25 * k.max_flow_l_min);  // ease towards the limit
  return std::max(flow, k.min_flow_l_min);
}

void Controller::StartApproach(double goal, State s) {
  goal_ = goal;
  Enter(s);
  volume_entry_ = volume_;
  h_entry_ = h_filtered_;
  p_entry_ = p_;
  t_verify_bad_ = -1.0;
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
  if (summary_.unloaded_heights_mm.size() == 1) {
    summary_.springback_mm = summary_.loaded_heights_mm.back() - h0;
    // The refit runs beside the loop (it takes longer than one period); the
    // press waits, closed and unloaded, until it is done.
    const std::vector<BulgeSample> samples = loading_samples_;
    const Material prior = c_.material;
    const Sheet sheet = c_.sheet();
    fit_ = std::async(std::launch::async, [samples, prior, sheet] { return FitSwift(samples, prior, sheet); });
    sub_ = 2;
    return;
  }
  Decide();
}

void Controller::Decide() {
  const auto& k = c_.control;
  const double target = c_.target_height_mm;
  const double h0 = last_unloaded_;
  const BulgeModel& mf = fitted_ ? *fitted_ : model_;
  offset_ = h0 - mf.UnloadedHeight(loaded_max_);
  const double gap = target - h0;
  if (o_.progress)
    o_.progress("unloaded height " + std::to_string(h0) + " mm (loaded " + std::to_string(loaded_max_) + " mm, gap " +
                std::to_string(gap) + " mm)");
  if (gap <= k.tolerance_mm) {
    Enter(State::kVent);
    return;
  }
  if (summary_.steps >= k.max_steps) {
    summary_.notes += "stopped after control.max_steps re-approach steps short of the target; ";
    Enter(State::kVent);
    return;
  }
  double goal = mf.LoadedHeightForUnloaded(target - k.margin_mm - offset_);
  if (goal <= loaded_max_ + 0.02) goal = loaded_max_ + std::max(0.02, 0.5 * (gap - k.margin_mm));
  ++summary_.steps;
  StartApproach(goal, State::kApproach);
}

void Controller::FinishFit() {
  try {
    SwiftFitSummary fit = fit_.get();
    fitted_.emplace(fit.material, c_.sheet());
    summary_.fitted = true;
    summary_.fitted_material = fit.material;
    if (o_.progress)
      o_.progress("refit: K = " + std::to_string(fit.material.k_mpa) + " MPa, eps0 = " + std::to_string(fit.material.eps0) +
                  ", n = " + std::to_string(fit.material.n) + " (rms " + std::to_string(fit.rms_before_bar) + " -> " +
                  std::to_string(fit.rms_after_bar) + " bar)");
  } catch (const std::exception& e) {
    summary_.notes += std::string("refit skipped: ") + e.what() + "; ";
  }
  Decide();
}

void Controller::StepStateMachine() {
  const auto& k = c_.control;
  const double dt_state = t_ - t_state_;
  switch (state_) {
    case State::kChecks: {
      vent_ = true;
      inlet_ = false;
      pump_target_ = 0.0;
      if (!io_ok_) break;
      if (std::abs(p_) > c_.safety.zero_pressure_bar) {
        Fault("CHECK_PRESSURE", "pressure " + std::to_string(p_) + " bar at the start: must be within safety.zero_pressure_bar = " +
                                    std::to_string(c_.safety.zero_pressure_bar) + " of zero (is the press vented?)");
        break;
      }
      if (c_.map.Has("vent_valve_feedback") && !vent_fb_ && dt_state > c_.safety.vent_test_timeout_s) {
        Fault("VENT_TEST", "the vent valve did not report open within safety.vent_test_timeout_s");
        break;
      }
      const double min_checks = c_.map.Has("watchdog_echo") ? c_.safety.watchdog_echo_timeout_s + 0.1 : 0.3;
      if (dt_state >= std::max(min_checks, 0.5) && have_h_ && vent_fb_ && values_["fault_word"] == 0.0) {
        volume_fill_start_ = volume_;
        Enter(State::kFill);
      }
      break;
    }
    case State::kFill: {
      inlet_ = true;
      pump_target_ = k.fill_flow_l_min;
      const double delivered = volume_ - volume_fill_start_;
      if (sub_ == 0) {  // purge air through the open vent
        vent_ = true;
        if (delivered >= k.purge_volume_l) {
          sub_ = 1;
          vent_ = false;
          t_vent_closed_ = t_;
          volume_fill_start_ = volume_;
        }
      } else {  // closed: fill until the sheet carries pressure
        vent_ = false;
        const double limit_l = 3.0 * CapVolume(a_, 0.1 * c_.target_height_mm) / kMm3PerL + 1.0;
        if (p_ >= k.contact_pressure_bar) {
          const double first = model_.LoadedHeightForUnloaded(k.first_stop_fraction * c_.target_height_mm);
          StartApproach(first, State::kForm);
        } else if (delivered > limit_l) {
          Fault("FILL", "no pressure after " + std::to_string(delivered) + " L with the vent closed (vent stuck open or leak?)");
        }
      }
      break;
    }
    case State::kForm:
    case State::kApproach: {
      vent_ = false;
      inlet_ = true;
      if (h_filtered_ > loaded_max_ + 0.05 && p_ > 0.0) loading_samples_.push_back({h_filtered_, p_});
      if (state_ == State::kForm && goal_ - h_filtered_ < k.approach_band_mm) Enter(State::kApproach);
      // Volume the model says is needed (plus allowance): never command more.
      const double allowed_l = (CapVolume(a_, goal_) - CapVolume(a_, h_entry_)) / kMm3PerL * (1.0 + k.volume_allowance) + 0.5 +
                               c_.cavity_volume_l * p_limit_ / 10.0 / 2200.0;
      const double lead = h_rate_ * (3.0 * period_ + 0.06);
      if (h_filtered_ + std::max(0.0, lead) >= goal_) {
        pump_target_ = pump_cmd_ = 0.0;
        loaded_max_ = std::max(loaded_max_, h_filtered_);
        Enter(State::kHold);
      } else if (volume_ - volume_entry_ > allowed_l) {
        pump_target_ = pump_cmd_ = 0.0;
        summary_.notes += "volume cap reached before the height goal; ";
        loaded_max_ = std::max(loaded_max_, h_filtered_);
        Enter(State::kHold);
      } else {
        pump_target_ = FlowForGoal();
      }
      break;
    }
    case State::kHold: {
      pump_target_ = pump_cmd_ = 0.0;
      inlet_ = false;
      vent_ = false;
      loaded_max_ = std::max(loaded_max_, h_filtered_);
      if (dt_state >= std::max(0.0, k.hold_s - 0.2)) {
        avg_h_.Add(h_);
        avg_p_.Add(p_);
      }
      if (dt_state >= k.hold_s && avg_h_.n > 0) {
        summary_.loaded_heights_mm.push_back(avg_h_.mean());
        p_loaded_ = avg_p_.mean();
        loaded_max_ = std::max(loaded_max_, avg_h_.mean());
        Enter(State::kUnload);
      }
      break;
    }
    case State::kUnload: {
      pump_target_ = pump_cmd_ = 0.0;
      inlet_ = false;
      if (sub_ == 0) {
        vent_ = true;
        if (p_ <= k.unload_pressure_bar) {
          vent_ = false;
          t_vent_closed_ = t_;
          sub_ = 1;
          t_sub_ = t_;
        }
      } else {
        vent_ = false;
        if (sub_ == 1 && t_ - t_sub_ >= k.settle_s) {
          avg_h_.Add(h_);
          avg_p_.Add(p_);
        }
        if (sub_ == 1 && t_ - t_sub_ >= k.settle_s + 0.25) AfterUnload();
        if (sub_ == 2 && fit_.valid() && fit_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) FinishFit();
      }
      break;
    }
    case State::kVent: {
      pump_target_ = pump_cmd_ = 0.0;
      inlet_ = false;
      vent_ = true;
      if (sub_ == 0 && p_ < 0.05 && dt_state > 0.3) {
        sub_ = 1;
        t_sub_ = t_;
      }
      if (sub_ == 1) {
        avg_h_.Add(h_);
        if (t_ - t_sub_ >= 0.3) {
          summary_.final_height_mm = avg_h_.mean();
          Enter(State::kDone);
        }
      }
      break;
    }
    case State::kDone:
    case State::kFaulted:
      pump_target_ = pump_cmd_ = 0.0;
      vent_ = true;
      inlet_ = false;
      break;
  }
}

void Controller::WriteOutputs() {
  // Slew limit on increases; stopping is immediate.
  const double max_step = c_.safety.pump_slew_l_min_per_s * period_;
  if (pump_target_ > pump_cmd_) pump_cmd_ = std::min(pump_target_, pump_cmd_ + max_step);
  else pump_cmd_ = pump_target_;
  pump_cmd_ = std::clamp(pump_cmd_, 0.0, c_.control.max_flow_l_min);
  ++watchdog_;
  std::vector<std::pair<std::string, double>> w = {{"pump_command", pump_cmd_}, {"watchdog", watchdog_}};
  // Valves are written on change, and again when the vent feedback disagrees
  // with the command for 0.2 s (a PLC that restarted or dropped a write).
  if (vent_fb_ == vent_ || !c_.map.Has("vent_valve_feedback")) t_vent_agree_ = t_;
  const bool refresh = t_ - t_vent_agree_ > 0.2 && ++coil_refresh_ % 10 == 0;
  if (vent_ != vent_written_ || refresh || state_ == State::kFaulted) w.emplace_back("vent_valve", vent_ ? 1.0 : 0.0);
  if (c_.map.Has("inlet_valve") && (inlet_ != inlet_written_ || refresh || state_ == State::kFaulted))
    w.emplace_back("inlet_valve", inlet_ ? 1.0 : 0.0);
  // PlcIo writes coils first: on a fault the vent opens before anything else.
  if (!vent_ && vent_written_) t_vent_closed_ = t_;
  IoStatus st = io_.Write(w);
  if (st.ok()) {
    vent_written_ = vent_;
    inlet_written_ = inlet_;
  } else if (state_ != State::kFaulted) {
    Fault(ModbusFaultCode(st.error), st.message);
    io_.Write({{"vent_valve", 1.0}, {"pump_command", 0.0}});
  }
}

void Controller::Log() {
  LogRow r;
  r.t_s = t_;
  r.utc = UtcNow();
  r.state = Name(state_);
  r.pressure_bar = p_;
  r.height_mm = h_;
  r.volume_l = volume_;
  r.pump_command_l_min = pump_cmd_;
  r.pump_feedback_l_min = pump_fb_;
  r.vent_command = vent_;
  r.vent_feedback = vent_fb_;
  r.inlet_command = inlet_;
  r.model_pressure_bar = 10.0 * model_.PressureMpa(std::max(0.0, h_), PlasticEstimate());
  r.goal_mm = goal_;
  r.fault = row_fault_;
  row_fault_.clear();
  log_.Append(r);
  if (o_.on_row) o_.on_row(r);
  rows_.push_back(r);
}

RunSummary Controller::Run() {
  std::filesystem::create_directories(o_.out_dir);
  summary_.target_height_mm = c_.target_height_mm;
  summary_.pressure_limit_bar = p_limit_;
  log_.Open(o_.out_dir / "run.csv",
            {{"started_utc", UtcNow()},
             {"config_file", c_.source.string()},
             {"config", nlohmann::json::parse(c_.text, nullptr, false).dump()},
             {"modbus", c_.modbus.url},
             {"gauge", c_.gauge.source == "serial" ? c_.gauge.device : std::string("modbus")},
             {"material", nlohmann::json::parse(MaterialToJson(c_.material)).dump()},
             {"die_diameter_mm", std::to_string(c_.die_diameter_mm)},
             {"sheet_thickness_mm", std::to_string(c_.thickness_mm)},
             {"target_height_mm", std::to_string(c_.target_height_mm)},
             {"rate_hz", std::to_string(c_.control.rate_hz)},
             {"pressure_limit_bar", std::to_string(p_limit_)}});
  // Optional real-time scheduling of this (the I/O) thread, restored at the end.
  int old_policy = 0;
  sched_param old_param{};
  pthread_getschedparam(pthread_self(), &old_policy, &old_param);
  if (c_.control.realtime_priority > 0) {
    sched_param rt{};
    rt.sched_priority = c_.control.realtime_priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt) != 0)
      summary_.notes += "control.realtime_priority: SCHED_FIFO not permitted, normal scheduling; ";
    // Page faults on evicted code or data stall a loop for as long as the disk takes.
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) summary_.notes += "control.realtime_priority: mlockall not permitted; ";
  }
  t0_ = std::chrono::steady_clock::now();
  IoStatus conn = client_.Connect();
  if (!conn.ok()) Fault("MODBUS_CONNECTION", conn.message);
  if (gauge_) {
    IoStatus g = gauge_->Open();
    if (!g.ok()) Fault("GAUGE_UNPLUGGED", g.message);
  }
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const long period_ns = static_cast<long>(period_ * 1e9);
  while (true) {
    t_ = Now();
    stats_.Tick(t_);
    ReadInputs();
    SafetyChecks();
    StepStateMachine();
    WriteOutputs();
    Log();
    if (o_.progress && t_ - t_last_progress_ >= o_.progress_interval_s) {
      t_last_progress_ = t_;
      char b[200];
      std::snprintf(b, sizeof(b), "[%-8s] t=%6.2f s  p=%6.3f bar  h=%8.3f mm  goal=%8.3f mm  pump=%6.1f L/min", Name(state_), t_, p_,
                    h_, goal_, pump_cmd_);
      o_.progress(b);
    }
    if (state_ == State::kDone) break;
    if (state_ == State::kFaulted && t_ - t_fault_ >= c_.safety.fault_vent_hold_s) break;
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec > next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec > next.tv_nsec)) {
      // Overrun (the loop or the machine stalled): restart the schedule one
      // period from now rather than catching up with a burst of loops.
      next = now;
      next.tv_nsec += period_ns;
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
    }
    {
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
      }
    }
  }
  pthread_setschedparam(pthread_self(), old_policy, &old_param);
  log_.Close();
  if (gauge_) gauge_->Close();
  client_.Close();
  summary_.state = state_ == State::kDone ? "done" : "faulted";
  const LoopStatsSummary ls = stats_.Summarize();
  summary_.loop_rate_hz = ls.rate_hz;
  summary_.loop_period_p50_ms = ls.p50_ms;
  summary_.loop_period_p99_ms = ls.p99_ms;
  summary_.loop_period_max_ms = ls.max_ms;
  summary_.loops = ls.loops;
  summary_.duration_s = t_;
  summary_.modbus_transactions = client_.transactions();
  summary_.modbus_failures = client_.failures();
  WriteTextAtomically(o_.out_dir / "summary.json", summary_.ToJson());
  if (o_.write_plot) {
    try {
      WriteRunPlot(o_.out_dir / "run.png", rows_, model_, fitted_ ? &*fitted_ : nullptr, c_.target_height_mm);
    } catch (const std::exception& e) {
      if (o_.progress) o_.progress(std::string("plot not written: ") + e.what());
    }
  }
  return summary_;
}

}  // namespace

RunSummary RunPress(const PressConfig& config, const RunOptions& options) {
  config.Check();
  if (options.out_dir.empty()) throw Error("press run: --out DIR is required");
  const auto previous = options.out_dir / "summary.json";
  if (!options.reset && std::filesystem::exists(previous)) {
    std::ifstream in(previous);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_discarded() && j.is_object() && j.value("state", "") == "faulted") {
      std::string cause = "?";
      if (j.contains("faults") && j["faults"].is_array() && !j["faults"].empty()) cause = j["faults"][0].value("code", "?");
      throw Error(previous.string() + ": the last run in this folder faulted (" + cause +
                  ") and is latched; inspect the press and run.csv, then reset (anamorph press run --reset)");
    }
  }
  Controller controller(config, options);
  return controller.Run();
}

}  // namespace anamorph::press
