#include "anamorph/studio/press_dashboard.h"

#include <chrono>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "anamorph/press/controller.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/run_log.h"
#include "anamorph/press/simulator.h"
#include "anamorph/press/simulator_for_config.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

using nlohmann::json;

// The simulated press matching a configuration (the same map, die, sheet and material).
press::SimulatorOptions SimulatorFor(const press::PressConfig& c, const PressDashboardOptions& dashboard) {
  press::SimulatorOptions o = press::SimulatorOptionsFor(c);
  o.tcp_url = "tcp://127.0.0.1:0";
  o.gauge_pty = true;
  o.time_scale = dashboard.time_scale;
  o.watchdog_timeout_ms = dashboard.watchdog_ms;
  return o;
}

json SampleJson(const PressSample& s) {
  return {{"t_s", s.t_s}, {"pressure_bar", s.pressure_bar}, {"height_mm", s.height_mm}, {"volume_l", s.volume_l},
          {"state", s.state}, {"vent", s.vent}};
}

}  // namespace

PressDashboard::PressDashboard(piece::PieceLayout layout, PressDashboardOptions options)
    : layout_(std::move(layout)), options_(options) {}

PressDashboard::~PressDashboard() {
  Stop();
  job_.Wait();
}

void PressDashboard::Start(const std::string& json_body) {
  bool reset = false;
  if (json_body.find_first_not_of(" \t\r\n") != std::string::npos) {
    const json body = json::parse(json_body, nullptr, false);
    if (body.is_discarded() || !body.is_object()) throw RequestError(400, "the request body is not a JSON object");
    if (body.contains("reset")) {
      if (!body["reset"].is_boolean()) throw RequestError(400, "reset: expected true or false, got " + body["reset"].dump());
      reset = body["reset"].get<bool>();
    }
  }
  press::PressConfig config;
  if (std::filesystem::is_regular_file(layout_.press_config())) config = press::LoadPressConfig(layout_.press_config());
  else if (options_.simulator) config = press::DefaultPressConfig();
  else
    throw RequestError(409, "the piece has no press.json: copy examples/press/press.json into it (or start the studio with --press-simulator)");
  if (job_.running()) throw RequestError(409, "the press is already running");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.clear();
    faults_.clear();
    ++runs_;
  }
  grown_.notify_all();
  stop_ = false;
  const PressDashboardOptions options = options_;
  const std::filesystem::path out = layout_.press();
  job_.Start([this, config, options, out, reset](const BackgroundJob::Progress& progress, const BackgroundJob::Cancelled&) {
    press::PressConfig c = config;
    std::unique_ptr<press::PressSimulator> sim;
    if (options.simulator) {
      sim = std::make_unique<press::PressSimulator>(SimulatorFor(c, options));
      sim->Start();
      c.modbus.url = sim->tcp_url();
      c.gauge.source = "serial";
      c.gauge.device = sim->gauge_device();
      progress("simulator: modbus " + sim->tcp_url() + ", gauge " + sim->gauge_device());
    }
    press::RunOptions o;
    o.out_dir = out;
    o.quiet = true;
    o.stop = &stop_;
    o.reset = reset;
    o.progress = [&](const std::string& line) {
      progress(line);
      // "FAULT CODE at t=... s: message -> venting"
      if (line.rfind("FAULT ", 0) == 0) {
        const size_t space = line.find(' ', 6), colon = line.find(": ");
        std::lock_guard<std::mutex> lock(mutex_);
        faults_.emplace_back(line.substr(6, space - 6), colon == std::string::npos ? line : line.substr(colon + 2));
      }
    };
    o.on_row = [this](const press::LogRow& r) {
      OnRow({r.t_s, r.pressure_bar, r.height_mm, r.volume_l, r.state, r.vent_feedback, r.fault});
    };
    const press::RunSummary summary = press::RunPress(c, o);
    if (sim) sim->Stop();
    return summary.ToJson();
  });
}

void PressDashboard::Stop() {
  stop_ = true;
  grown_.notify_all();
}

void PressDashboard::OnRow(const PressSample& s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(s);
  }
  grown_.notify_all();
}

size_t PressDashboard::sample_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return samples_.size();
}

std::string PressDashboard::StatusJson() const {
  const json job = json::parse(job_.StatusJson());
  std::lock_guard<std::mutex> lock(mutex_);
  json faults = json::array();
  for (const auto& [code, message] : faults_) faults.push_back({{"code", code}, {"message", message}});
  std::string state = samples_.empty() ? "idle" : samples_.back().state;
  if (job["state"] == "done" && job["result"].is_object()) state = job["result"].value("state", state);
  if (job["state"] == "failed") state = "not started";
  return json{{"running", job["state"] == "running"},
              {"state", state},
              {"vent", samples_.empty() ? json() : json(samples_.back().vent)},
              {"samples", samples_.size()},
              {"faults", faults},
              {"last", samples_.empty() ? json() : SampleJson(samples_.back())},
              {"stop_requested", stop_.load()},
              {"simulator", options_.simulator},
              {"job", job}}
      .dump();
}

std::string PressDashboard::SamplesJson(int& run, size_t& from, int timeout_ms) const {
  std::unique_lock<std::mutex> lock(mutex_);
  grown_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                  [&] { return run != runs_ || samples_.size() > from; });
  if (run != runs_) {
    run = runs_;
    from = 0;
  }
  json rows = json::array();
  for (size_t i = from; i < samples_.size(); ++i) {
    const PressSample& s = samples_[i];
    rows.push_back({s.t_s, s.pressure_bar, s.height_mm, s.volume_l});
  }
  from = samples_.size();
  return rows.dump();
}

}  // namespace anamorph::studio
