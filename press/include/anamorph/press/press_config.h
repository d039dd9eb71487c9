#pragma once
// Press configuration file (JSON): Modbus endpoint and register map, height
// gauge, die, sheet, material, control and safety options. Every field is
// documented in docs/press.md; LoadPressConfig checks everything before
// anything moves.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "anamorph/press/bulge_model.h"
#include "anamorph/press/material.h"
#include "anamorph/press/register_codec.h"

namespace anamorph::press {

enum class RegisterType { kCoil, kDiscrete, kInput, kHolding };
RegisterType ParseRegisterType(const std::string& text);
std::string ToString(RegisterType type);

// One named register: engineering value = raw * scale + offset.
struct RegisterSpec {
  std::string name;
  RegisterType type = RegisterType::kInput;
  int address = 0;
  RegisterFormat format = RegisterFormat::kU16;
  WordOrder word_order = WordOrder::kABCD;
  double scale = 1.0;
  double offset = 0.0;
  // Plausible engineering range; a reading outside is a sensor fault (for
  // example a broken 4-20 mA wire reads below 4 mA).
  double valid_min = -1e30;
  double valid_max = 1e30;
  std::string unit;

  int Count() const { return type == RegisterType::kCoil || type == RegisterType::kDiscrete ? 1 : RegisterCount(format); }
  double ToEngineering(double raw) const { return raw * scale + offset; }
  double ToRaw(double engineering) const { return (engineering - offset) / scale; }
};

// Register names the controller knows. Required: pump_command, pump_feedback,
// vent_valve, pressure, watchdog, fault_word.
const std::vector<std::string>& KnownRegisterNames();
const std::vector<std::string>& RequiredRegisterNames();

struct RegisterMap {
  std::map<std::string, RegisterSpec> registers;
  bool Has(const std::string& name) const { return registers.count(name) != 0; }
  const RegisterSpec& Get(const std::string& name) const;
  // Unknown names, overlapping addresses, wrong table for a name, missing
  // required registers: anamorph::Error.
  void Check() const;
};

// The documented default map served by the simulator (docs/press.md).
RegisterMap DefaultRegisterMap();

// Modbus endpoint: tcp://HOST:PORT or rtu:DEVICE?baud=115200&parity=N&data=8&stop=1.
struct ModbusEndpoint {
  enum class Kind { kTcp, kRtu } kind = Kind::kTcp;
  std::string host = "127.0.0.1";
  int port = 502;
  std::string device;
  int baud = 115200;
  char parity = 'N';
  int data_bits = 8;
  int stop_bits = 1;
  std::string ToUrl() const;
};
ModbusEndpoint ParseModbusUrl(const std::string& url);

struct ModbusOptions {
  std::string url = "tcp://127.0.0.1:1502";
  int unit_id = 1;
  int timeout_ms = 100;  // response timeout of one transaction
  int retries = 2;       // extra attempts per transaction before a fault
  void Check() const;
};

struct GaugeOptions {
  std::string source = "serial";  // "serial" or "modbus" (the `height` register)
  std::string device;             // serial device, e.g. /dev/ttyUSB0
  int baud = 115200;
  std::string mode = "stream";  // "stream": the gauge sends lines; "poll": send `query`, read one line
  std::string query = "?\r\n";
  std::string regex = R"(([-+]?[0-9]*\.?[0-9]+))";  // first capture group is the reading
  double scale = 1.0;                                 // mm per unit of the reading
  double offset_mm = 0.0;
  double min_mm = -5.0;   // plausible range
  double max_mm = 600.0;
  void Check() const;
};

struct ControlOptions {
  double rate_hz = 50.0;               // loop rate
  double max_flow_l_min = 400.0;       // pump command ceiling (see safety.watchdog_overshoot_budget_mm)
  double fill_flow_l_min = 60.0;       // fill and purge flow
  double purge_volume_l = 0.5;         // water pushed through the open vent to purge air
  double contact_pressure_bar = 0.03;  // end of fill: the sheet starts to bulge
  double first_stop_fraction = 0.9;    // first forming stops at this fraction of the target (unloaded)
  double approach_band_mm = 8.0;       // form -> approach when this close to the loaded goal
  double decel_time_s = 0.8;           // flow = remaining model volume / decel_time_s
  double min_flow_l_min = 3.0;         // creep flow at the end of an approach
  double hold_s = 0.4;                 // hold at the loaded goal before unloading
  double unload_pressure_bar = 0.15;   // partial unload to measure springback
  double settle_s = 0.3;               // settle before averaging the unloaded height
  double tolerance_mm = 0.2;           // done when target - unloaded height <= tolerance
  double margin_mm = 0.1;              // aim this far below the target on re-approach
  int max_steps = 8;                   // re-approach steps after the first stop
  double volume_allowance = 0.15;      // commanded volume may exceed the model's by this fraction (+0.5 L)
  // Priors of the pump until the purge has identified it (docs/press.md, "Identification").
  double pump_time_constant_s = 0.1;   // first-order lag of the pump's flow behind its command
  double pump_dead_time_s = 0.0;       // delay before the pump responds at all
  double stop_ahead_s = 0.06;          // stop this much earlier than the pump's lag and the filter delay need
  double decel_lag_factor = 3.0;       // the deceleration lasts at least this many (time constant + dead time)
  double filter_window_s = 0.1;        // height and pressure-rate averaging window
  double vented_pressure_bar = 0.05;   // the final vent is done below this pressure ...
  double measure_s = 0.3;              // ... and the vented height is averaged this long
  // SCHED_FIFO priority of the loop and gauge-reader threads (1..99; where the
  // system does not permit it, normal scheduling and a note), 0 = normal scheduling.
  int realtime_priority = 20;
  void Check() const;
};

struct SafetyOptions {
  double max_pressure_bar = 15.0;
  double instability_margin = 0.1;         // stay this fraction below the model's maximum pressure
  double max_pressure_rate_bar_s = 6.0;
  double max_pressure_drop_bar_s = 4.0;    // sudden drop with the vent closed: burst or leak
  double max_height_jump_mm = 4.0;         // between two gauge samples
  double verify_tolerance_l = 0.6;         // Klipper-style verify: injected vs model volume
  double verify_fraction = 0.08;
  double verify_time_s = 0.4;
  double gauge_max_age_ms = 250.0;
  double gauge_stuck_s = 0.5;              // unchanged reading while pumping
  double max_run_time_s = 600.0;
  double pump_slew_l_min_per_s = 1200.0;   // command slew limit
  double pump_feedback_tolerance_l_min = 30.0;
  double pump_feedback_time_s = 0.5;
  double watchdog_echo_timeout_s = 0.5;
  double zero_pressure_bar = 0.25;         // checks: pressure near zero
  double vent_test_timeout_s = 0.5;
  double fault_vent_hold_s = 0.6;          // keep venting after a fault before returning
  double pump_feedback_fraction = 0.1;     // pump feedback tolerance as a fraction of the expected flow (or the absolute one)
  double leak_limit_l_min = 12.0;          // volume balance: water unaccounted for faster than this is a leak
  double leak_window_s = 0.8;              // balance taken over this window
  double leak_time_s = 0.2;                // and beyond the limit this long
  double vent_confirm_timeout_s = 2.0;     // after a fault: exit 4 when the vent is not confirmed within this
  // The PLC must stop the pump and open the vent when the watchdog register
  // has not changed for this long (docs/press.md, "PLC watchdog").
  double plc_watchdog_timeout_s = 0.1;
  double watchdog_overshoot_budget_mm = 2.0;  // refuse to start when watchdog x max flow could raise the dome more
  void Check() const;
};

// Plant identification during purge and fill (docs/press.md, "Identification"):
// the pump's step response through the open vent, the cavity's compliance
// from the volume balance of the first stroke. Outside these bounds the run
// refuses to form.
struct IdentifyOptions {
  double min_s = 1.0;                    // record the step response at least this long
  double settle_time_constants = 4.0;    // and at least this many time constants after the dead time
  double max_s = 8.0;                    // a pump that has not settled by then is implausible
  double max_time_constant_s = 2.0;
  double max_dead_time_s = 0.5;
  double gain_tolerance = 0.2;           // feedback / command in steady state within 1 +- this
  double max_fit_rms_fraction = 0.1;     // rms fit residual within this fraction of the step
  double compliance_pressure_bar = 1.0;  // compliance fitted on the first stroke up to this pressure
  double max_compliance_l_per_bar = 0.1; // more is trapped air or a leak
  void Check() const;
};

struct PressConfig {
  std::filesystem::path source;  // file it came from (for relative paths)
  std::string text;              // the file as read (recorded in the run log)
  ModbusOptions modbus;
  GaugeOptions gauge;
  RegisterMap map;
  double die_diameter_mm = 1000.0;
  double cavity_volume_l = 40.0;  // water under the sheet at zero pressure (compressibility)
  double water_bulk_modulus_mpa = kWaterBulkModulusMpa;  // prior compliance = cavity volume / bulk modulus
  double thickness_mm = 1.0;
  std::string material_name = "304";
  Material material;
  double target_height_mm = 120.0;
  ControlOptions control;
  SafetyOptions safety;
  IdentifyOptions identify;

  Sheet sheet() const { return Sheet{die_diameter_mm / 2.0, thickness_mm}; }
  void Check() const;
  // Command-line overrides: an empty string or a height <= 0 keeps the file's.
  // `gauge` is a serial device, or "modbus" for the height register.
  void Override(const std::string& modbus_url, const std::string& gauge, double target_height);
  std::string GaugeName() const;  // the serial device, or "modbus"
};

// Reads and checks a configuration; throws anamorph::Error with the file and field.
PressConfig LoadPressConfig(const std::filesystem::path& path);
PressConfig ParsePressConfig(const std::string& json_text, const std::filesystem::path& source);
// Default configuration (default register map, 1000 mm die, 1 mm 304, 120 mm).
PressConfig DefaultPressConfig();
std::string DefaultPressConfigJson();

}  // namespace anamorph::press
