#pragma once
// The real press: the PLC over Modbus TCP/RTU (named registers of the map)
// and the height gauge on a serial port or in the PLC's `height` register.
// Runs on the wall clock (CLOCK_MONOTONIC).
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "anamorph/press/gauge_reader.h"
#include "anamorph/press/modbus_client.h"
#include "anamorph/press/plc_io.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/press_hardware.h"

namespace anamorph::press {

class ModbusPressHardware : public PressHardware {
 public:
  // Throws anamorph::Error for a bad gauge expression.
  explicit ModbusPressHardware(const PressConfig& config);
  IoStatus Open() override;
  PressState Read() override;
  IoStatus Write(const PressCommand& command) override;
  void Close() override;
  double Now() const override;
  void WaitUntil(double t_s) override;
  bool RealTime() const override { return true; }
  void OnFault() override { client_.SetRetries(0); }
  long transactions() const override { return client_.transactions(); }
  long failures() const override { return client_.failures(); }
  std::string Describe() const override;

 private:
  PressConfig config_;
  ModbusClient client_;
  PlcIo io_;
  std::unique_ptr<GaugeReader> gauge_;
  std::vector<std::string> read_names_;
  std::map<std::string, double> values_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  long plc_height_sequence_ = 0;
};

}  // namespace anamorph::press
