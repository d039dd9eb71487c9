#include "anamorph/press/modbus_press_hardware.h"

#include <time.h>

#include <cerrno>
#include <cmath>

namespace anamorph::press {

ModbusPressHardware::ModbusPressHardware(const PressConfig& config)
    : config_(config), client_(config.modbus), io_(config.map, client_) {
  // Inputs, and the outputs the PLC echoes; the `height` register only when it is the gauge.
  for (const auto& [name, spec] : config_.map.registers) {
    if (spec.type == RegisterType::kCoil || spec.type == RegisterType::kHolding) {
      if (name != "pump_feedback" && name != "pressure" && name != "volume" && name != "fault_word" && name != "watchdog_echo" &&
          name != "height")
        continue;
    }
    if (name == "height" && config_.gauge.source != "modbus") continue;
    read_names_.push_back(name);
  }
  // The gauge's lines are stamped on this hardware's clock when they are read at the port.
  if (config_.gauge.source == "serial") gauge_ = std::make_unique<GaugeReader>(config_.gauge, [this] { return Now(); });
}

IoStatus ModbusPressHardware::Open() {
  t0_ = std::chrono::steady_clock::now();
  IoStatus st = client_.Connect();
  if (gauge_) {
    IoStatus g = gauge_->Open();
    if (st.ok() && !g.ok()) {
      g.error = IoError::kUnplugged;
      return g;
    }
  }
  return st;
}

double ModbusPressHardware::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void ModbusPressHardware::WaitUntil(double t_s) {
  const double dt = t_s - Now();
  if (dt <= 0.0) return;
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const long ns = static_cast<long>(dt * 1e9);
  timespec next{now.tv_sec + ns / 1000000000L, now.tv_nsec + ns % 1000000000L};
  if (next.tv_nsec >= 1000000000L) {
    next.tv_nsec -= 1000000000L;
    ++next.tv_sec;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
  }
}

PressState ModbusPressHardware::Read() {
  PressState s;
  s.plc = io_.Read(read_names_, values_);
  s.t_s = Now();
  const RegisterMap& m = config_.map;
  if (s.plc.ok()) {
    s.pressure_bar = values_["pressure"];
    s.pump_feedback_l_min = values_["pump_feedback"];
    s.fault_word = values_["fault_word"];
    s.has_volume = m.Has("volume");
    if (s.has_volume) s.volume_l = values_["volume"];
    s.has_vent_feedback = m.Has("vent_valve_feedback");
    if (s.has_vent_feedback) s.vent_feedback = values_["vent_valve_feedback"] != 0.0;
    s.has_watchdog_echo = m.Has("watchdog_echo");
    if (s.has_watchdog_echo) s.watchdog_echo = values_["watchdog_echo"];
  }
  if (gauge_) {
    s.gauge = gauge_->Poll(s.t_s);
    s.height_samples = gauge_->TakeSamples();
    s.height = gauge_->latest();
  } else if (s.plc.ok()) {
    s.height = GaugeSample{values_["height"], s.t_s, ++plc_height_sequence_, s.t_s};
    s.height_samples.push_back(*s.height);
  }
  return s;
}

IoStatus ModbusPressHardware::Write(const PressCommand& c) {
  std::vector<std::pair<std::string, double>> w = {{"pump_command", c.pump_l_min}, {"watchdog", c.watchdog}};
  if (c.write_vent) w.emplace_back("vent_valve", c.vent_open ? 1.0 : 0.0);
  if (c.write_inlet && config_.map.Has("inlet_valve")) w.emplace_back("inlet_valve", c.inlet_open ? 1.0 : 0.0);
  // PlcIo writes coils first: on a fault the vent opens before anything else.
  return io_.Write(w);
}

void ModbusPressHardware::Close() {
  if (gauge_) gauge_->Close();
  client_.Close();
}

std::string ModbusPressHardware::Describe() const {
  return "modbus " + config_.modbus.url + ", gauge " + config_.GaugeName();
}

}  // namespace anamorph::press
