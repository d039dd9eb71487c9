#include "anamorph/press/press_config.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/json_reader.h"

namespace anamorph::press {

using nlohmann::json;

// The sections of press.json read field for field (ReadJsonObject); their
// keys are the members' names.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ModbusOptions, url, unit_id, timeout_ms, retries)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GaugeOptions, source, device, baud, mode, query, regex, scale, offset_mm,
                                                min_mm, max_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ControlOptions, rate_hz, max_flow_l_min, fill_flow_l_min, purge_volume_l,
                                                contact_pressure_bar, first_stop_fraction, approach_band_mm, decel_time_s,
                                                min_flow_l_min, hold_s, unload_pressure_bar, settle_s, tolerance_mm,
                                                margin_mm, max_steps, volume_allowance, realtime_priority,
                                                pump_time_constant_s, pump_dead_time_s, stop_ahead_s, decel_lag_factor,
                                                filter_window_s, vented_pressure_bar, measure_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SafetyOptions, max_pressure_bar, instability_margin, max_pressure_rate_bar_s,
                                                max_pressure_drop_bar_s, max_height_jump_mm, verify_tolerance_l,
                                                verify_fraction, verify_time_s, gauge_max_age_ms, gauge_stuck_s,
                                                max_run_time_s, pump_slew_l_min_per_s, pump_feedback_tolerance_l_min,
                                                pump_feedback_time_s, watchdog_echo_timeout_s, zero_pressure_bar,
                                                vent_test_timeout_s, fault_vent_hold_s, pump_feedback_fraction,
                                                leak_limit_l_min, leak_window_s, leak_time_s, vent_confirm_timeout_s,
                                                plc_watchdog_timeout_s, watchdog_overshoot_budget_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(IdentifyOptions, min_s, settle_time_constants, max_s, max_time_constant_s,
                                                max_dead_time_s, gain_tolerance, max_fit_rms_fraction,
                                                compliance_pressure_bar, max_compliance_l_per_bar)

namespace {

void Rule(bool ok, const std::string& field, const std::string& value, const std::string& rule) {
  if (!ok) throw Error(field + " = " + value + ": " + rule);
}
void Rule(bool ok, const std::string& field, double value, const std::string& rule) { Rule(ok, field, Str(value), rule); }

// A section of press.json: strict, and any object may carry a "comment".
JsonReader Section(const json& j, std::string where) {
  JsonReader reader(j, std::move(where));
  reader.Allow("comment");
  return reader;
}

struct NameRule {
  const char* name;
  RegisterType type1;
  RegisterType type2;
};
const NameRule kNameRules[] = {
    {"pump_command", RegisterType::kHolding, RegisterType::kHolding},
    {"pump_feedback", RegisterType::kInput, RegisterType::kHolding},
    {"vent_valve", RegisterType::kCoil, RegisterType::kCoil},
    {"vent_valve_feedback", RegisterType::kDiscrete, RegisterType::kDiscrete},
    {"inlet_valve", RegisterType::kCoil, RegisterType::kCoil},
    {"pressure", RegisterType::kInput, RegisterType::kHolding},
    {"volume", RegisterType::kInput, RegisterType::kHolding},
    {"watchdog", RegisterType::kHolding, RegisterType::kHolding},
    {"watchdog_echo", RegisterType::kInput, RegisterType::kHolding},
    {"fault_word", RegisterType::kInput, RegisterType::kHolding},
    {"height", RegisterType::kInput, RegisterType::kHolding},
};

}  // namespace

RegisterType ParseRegisterType(const std::string& t) {
  if (t == "coil") return RegisterType::kCoil;
  if (t == "discrete") return RegisterType::kDiscrete;
  if (t == "input") return RegisterType::kInput;
  if (t == "holding") return RegisterType::kHolding;
  throw Error("type = \"" + t + "\": must be one of coil, discrete, input, holding");
}

std::string ToString(RegisterType t) {
  switch (t) {
    case RegisterType::kCoil: return "coil";
    case RegisterType::kDiscrete: return "discrete";
    case RegisterType::kInput: return "input";
    case RegisterType::kHolding: return "holding";
  }
  return "input";
}

const std::vector<std::string>& KnownRegisterNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& r : kNameRules) v.emplace_back(r.name);
    return v;
  }();
  return names;
}

const std::vector<std::string>& RequiredRegisterNames() {
  static const std::vector<std::string> names = {"pump_command", "pump_feedback", "vent_valve", "pressure", "watchdog", "fault_word"};
  return names;
}

const RegisterSpec& RegisterMap::Get(const std::string& name) const {
  auto it = registers.find(name);
  if (it == registers.end()) throw Error("register \"" + name + "\" is not in the register map");
  return it->second;
}

void RegisterMap::Check() const {
  for (const auto& [name, spec] : registers) {
    const NameRule* rule = nullptr;
    for (const auto& r : kNameRules) if (name == r.name) rule = &r;
    if (!rule) {
      std::string known;
      for (const auto& n : KnownRegisterNames()) known += (known.empty() ? "" : ", ") + n;
      throw Error("registers." + name + ": unknown register name (known: " + known + ")");
    }
    if (spec.type != rule->type1 && spec.type != rule->type2)
      throw Error("registers." + name + ".type = " + ToString(spec.type) + ": must be " + ToString(rule->type1) +
                  (rule->type1 != rule->type2 ? " or " + ToString(rule->type2) : ""));
    Rule(spec.address >= 0 && spec.address + spec.Count() <= 65536, "registers." + name + ".address", spec.address, "must be in 0..65535");
    const bool bit = spec.type == RegisterType::kCoil || spec.type == RegisterType::kDiscrete;
    if (bit != (spec.format == RegisterFormat::kBool))
      throw Error("registers." + name + ".format = " + ToString(spec.format) + ": " +
                  (bit ? "coils and discrete inputs are bool" : "registers are u16, s16, u32, s32 or f32"));
    Rule(spec.scale != 0.0 && std::isfinite(spec.scale), "registers." + name + ".scale", spec.scale, "must be finite and non-zero");
    Rule(spec.valid_min < spec.valid_max, "registers." + name + ".valid_min", spec.valid_min, "must be below valid_max");
  }
  for (const auto& req : RequiredRegisterNames())
    if (!Has(req)) throw Error("registers: the required register \"" + req + "\" is missing");
  // Overlaps inside one table (coils, discrete, input and holding are separate).
  std::vector<const RegisterSpec*> all;
  for (const auto& [n, s] : registers) all.push_back(&s);
  for (size_t i = 0; i < all.size(); ++i)
    for (size_t k = i + 1; k < all.size(); ++k) {
      const RegisterSpec& x = *all[i];
      const RegisterSpec& y = *all[k];
      if (x.type != y.type) continue;
      if (x.address < y.address + y.Count() && y.address < x.address + x.Count())
        throw Error("registers: \"" + x.name + "\" (" + ToString(x.type) + " " + Str(x.address) + ".." +
                    Str(x.address + x.Count() - 1) + ") overlaps \"" + y.name + "\" (" + ToString(y.type) + " " +
                    Str(y.address) + ".." + Str(y.address + y.Count() - 1) + "); give each its own address");
    }
}

RegisterMap DefaultRegisterMap() {
  RegisterMap m;
  auto add = [&](const char* name, RegisterType t, int addr, RegisterFormat f, const char* unit, double vmin = -1e30,
                 double vmax = 1e30) {
    RegisterSpec s;
    s.name = name;
    s.type = t;
    s.address = addr;
    s.format = f;
    s.unit = unit;
    s.valid_min = vmin;
    s.valid_max = vmax;
    m.registers[name] = s;
  };
  using T = RegisterType;
  using F = RegisterFormat;
  add("vent_valve", T::kCoil, 0, F::kBool, "open");
  add("inlet_valve", T::kCoil, 1, F::kBool, "open");
  add("vent_valve_feedback", T::kDiscrete, 0, F::kBool, "open");
  add("pump_command", T::kHolding, 0, F::kF32, "L/min");
  add("watchdog", T::kHolding, 2, F::kU16, "count");
  add("pressure", T::kInput, 0, F::kF32, "bar", -0.5, 40.0);
  add("pump_feedback", T::kInput, 2, F::kF32, "L/min");
  add("volume", T::kInput, 4, F::kF32, "L");
  add("fault_word", T::kInput, 6, F::kU16, "bits");
  add("watchdog_echo", T::kInput, 7, F::kU16, "count");
  add("height", T::kInput, 8, F::kF32, "mm", -5.0, 600.0);
  return m;
}

std::string ModbusEndpoint::ToUrl() const {
  if (kind == Kind::kTcp) return "tcp://" + host + ":" + Str(port);
  return "rtu:" + device + "?baud=" + Str(baud) + "&parity=" + std::string(1, parity) + "&data=" + Str(data_bits) +
         "&stop=" + Str(stop_bits);
}

ModbusEndpoint ParseModbusUrl(const std::string& url) {
  ModbusEndpoint e;
  const std::string hint = " (expected tcp://HOST:PORT or rtu:DEVICE?baud=115200)";
  if (url.rfind("tcp://", 0) == 0) {
    e.kind = ModbusEndpoint::Kind::kTcp;
    const std::string rest = url.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon + 1 >= rest.size())
      throw Error("modbus url \"" + url + "\": missing port" + hint);
    e.host = rest.substr(0, colon);
    if (e.host.empty()) throw Error("modbus url \"" + url + "\": missing host" + hint);
    const std::string port = rest.substr(colon + 1);
    if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5)
      throw Error("modbus url \"" + url + "\": port \"" + port + "\" is not a number" + hint);
    e.port = std::stoi(port);
    if (e.port > 65535) throw Error("modbus url \"" + url + "\": port must be 0..65535");
    return e;
  }
  if (url.rfind("rtu:", 0) == 0) {
    e.kind = ModbusEndpoint::Kind::kRtu;
    std::string rest = url.substr(4);
    const auto q = rest.find('?');
    e.device = rest.substr(0, q);
    if (e.device.empty()) throw Error("modbus url \"" + url + "\": missing serial device" + hint);
    if (q != std::string::npos) {
      std::stringstream params(rest.substr(q + 1));
      std::string kv;
      while (std::getline(params, kv, '&')) {
        const auto eq = kv.find('=');
        const std::string k = kv.substr(0, eq);
        const std::string v = eq == std::string::npos ? "" : kv.substr(eq + 1);
        try {
          if (k == "baud") e.baud = std::stoi(v);
          else if (k == "parity" && v.size() == 1 && std::string("NEO").find(v[0]) != std::string::npos) e.parity = v[0];
          else if (k == "data") e.data_bits = std::stoi(v);
          else if (k == "stop") e.stop_bits = std::stoi(v);
          else throw Error("");
        } catch (const std::exception&) {
          throw Error("modbus url \"" + url + "\": bad parameter \"" + kv + "\" (baud=N, parity=N|E|O, data=7|8, stop=1|2)");
        }
      }
    }
    Rule(e.baud > 0, "modbus url baud", e.baud, "must be > 0");
    return e;
  }
  throw Error("modbus url \"" + url + "\": unknown scheme" + hint);
}

void ModbusOptions::Check() const {
  ParseModbusUrl(url);
  Rule(unit_id >= 0 && unit_id <= 247, "modbus.unit_id", unit_id, "must be in 0..247");
  Rule(timeout_ms >= 1 && timeout_ms <= 10000, "modbus.timeout_ms", timeout_ms, "must be in 1..10000");
  Rule(retries >= 0 && retries <= 10, "modbus.retries", retries, "must be in 0..10");
}

void GaugeOptions::Check() const {
  Rule(source == "serial" || source == "modbus", "gauge.source", "\"" + source + "\"", "must be \"serial\" or \"modbus\"");
  if (source == "serial") {
    Rule(!device.empty(), "gauge.device", "\"\"", "a serial gauge needs a device (e.g. /dev/ttyUSB0) or --gauge DEVICE");
    Rule(mode == "stream" || mode == "poll", "gauge.mode", "\"" + mode + "\"", "must be \"stream\" or \"poll\"");
    Rule(mode != "poll" || !query.empty(), "gauge.query", "\"\"", "poll mode needs a query string");
    Rule(baud > 0, "gauge.baud", baud, "must be > 0");
  }
  Rule(scale != 0.0 && std::isfinite(scale), "gauge.scale", scale, "must be finite and non-zero");
  Rule(min_mm < max_mm, "gauge.min_mm", min_mm, "must be below gauge.max_mm");
}

void ControlOptions::Check() const {
  Rule(rate_hz >= 1.0 && rate_hz <= 1000.0, "control.rate_hz", rate_hz, "must be in 1..1000");
  Rule(max_flow_l_min > 0.0, "control.max_flow_l_min", max_flow_l_min, "must be > 0");
  Rule(fill_flow_l_min > 0.0 && fill_flow_l_min <= max_flow_l_min, "control.fill_flow_l_min", fill_flow_l_min, "must be in (0, max_flow_l_min]");
  Rule(purge_volume_l >= 0.0, "control.purge_volume_l", purge_volume_l, "must be >= 0");
  Rule(contact_pressure_bar > 0.0, "control.contact_pressure_bar", contact_pressure_bar, "must be > 0");
  Rule(first_stop_fraction > 0.3 && first_stop_fraction < 1.0, "control.first_stop_fraction", first_stop_fraction, "must be in (0.3, 1)");
  Rule(approach_band_mm > 0.0, "control.approach_band_mm", approach_band_mm, "must be > 0");
  Rule(decel_time_s > 0.0, "control.decel_time_s", decel_time_s, "must be > 0");
  Rule(min_flow_l_min > 0.0 && min_flow_l_min < max_flow_l_min, "control.min_flow_l_min", min_flow_l_min, "must be in (0, max_flow_l_min)");
  Rule(hold_s >= 0.0, "control.hold_s", hold_s, "must be >= 0");
  Rule(unload_pressure_bar > 0.0, "control.unload_pressure_bar", unload_pressure_bar, "must be > 0");
  Rule(settle_s >= 0.0, "control.settle_s", settle_s, "must be >= 0");
  Rule(tolerance_mm > 0.0, "control.tolerance_mm", tolerance_mm, "must be > 0");
  Rule(margin_mm >= 0.0 && margin_mm < tolerance_mm, "control.margin_mm", margin_mm, "must be in [0, tolerance_mm)");
  Rule(max_steps >= 1 && max_steps <= 50, "control.max_steps", max_steps, "must be in 1..50");
  Rule(volume_allowance >= 0.0 && volume_allowance <= 1.0, "control.volume_allowance", volume_allowance, "must be in [0, 1]");
  Rule(pump_time_constant_s > 0.0 && pump_time_constant_s <= 10.0, "control.pump_time_constant_s", pump_time_constant_s, "must be in (0, 10]");
  Rule(pump_dead_time_s >= 0.0 && pump_dead_time_s <= 2.0, "control.pump_dead_time_s", pump_dead_time_s, "must be in [0, 2]");
  Rule(stop_ahead_s >= 0.0 && stop_ahead_s <= 2.0, "control.stop_ahead_s", stop_ahead_s, "must be in [0, 2]");
  Rule(decel_lag_factor >= 0.0 && decel_lag_factor <= 20.0, "control.decel_lag_factor", decel_lag_factor, "must be in [0, 20]");
  Rule(vented_pressure_bar > 0.0, "control.vented_pressure_bar", vented_pressure_bar, "must be > 0");
  Rule(measure_s > 0.0, "control.measure_s", measure_s, "must be > 0");
  Rule(filter_window_s > 0.0 && filter_window_s <= 1.0, "control.filter_window_s", filter_window_s, "must be in (0, 1]");
  Rule(realtime_priority >= 0 && realtime_priority <= 99, "control.realtime_priority", realtime_priority, "must be in 0..99");
}

void SafetyOptions::Check() const {
  Rule(max_pressure_bar > 0.0, "safety.max_pressure_bar", max_pressure_bar, "must be > 0");
  Rule(instability_margin >= 0.0 && instability_margin < 1.0, "safety.instability_margin", instability_margin, "must be in [0, 1)");
  Rule(max_pressure_rate_bar_s > 0.0, "safety.max_pressure_rate_bar_s", max_pressure_rate_bar_s, "must be > 0");
  Rule(max_pressure_drop_bar_s > 0.0, "safety.max_pressure_drop_bar_s", max_pressure_drop_bar_s, "must be > 0");
  Rule(max_height_jump_mm > 0.0, "safety.max_height_jump_mm", max_height_jump_mm, "must be > 0");
  Rule(verify_tolerance_l > 0.0, "safety.verify_tolerance_l", verify_tolerance_l, "must be > 0");
  Rule(verify_fraction >= 0.0, "safety.verify_fraction", verify_fraction, "must be >= 0");
  Rule(verify_time_s >= 0.0, "safety.verify_time_s", verify_time_s, "must be >= 0");
  Rule(gauge_max_age_ms > 0.0, "safety.gauge_max_age_ms", gauge_max_age_ms, "must be > 0");
  Rule(gauge_stuck_s > 0.0, "safety.gauge_stuck_s", gauge_stuck_s, "must be > 0");
  Rule(max_run_time_s > 0.0, "safety.max_run_time_s", max_run_time_s, "must be > 0");
  Rule(pump_slew_l_min_per_s > 0.0, "safety.pump_slew_l_min_per_s", pump_slew_l_min_per_s, "must be > 0");
  Rule(pump_feedback_tolerance_l_min > 0.0, "safety.pump_feedback_tolerance_l_min", pump_feedback_tolerance_l_min, "must be > 0");
  Rule(pump_feedback_time_s > 0.0, "safety.pump_feedback_time_s", pump_feedback_time_s, "must be > 0");
  Rule(watchdog_echo_timeout_s > 0.0, "safety.watchdog_echo_timeout_s", watchdog_echo_timeout_s, "must be > 0");
  Rule(zero_pressure_bar > 0.0, "safety.zero_pressure_bar", zero_pressure_bar, "must be > 0");
  Rule(vent_test_timeout_s > 0.0, "safety.vent_test_timeout_s", vent_test_timeout_s, "must be > 0");
  Rule(fault_vent_hold_s >= 0.0, "safety.fault_vent_hold_s", fault_vent_hold_s, "must be >= 0");
  Rule(pump_feedback_fraction >= 0.0 && pump_feedback_fraction < 1.0, "safety.pump_feedback_fraction", pump_feedback_fraction, "must be in [0, 1)");
  Rule(leak_limit_l_min > 0.0, "safety.leak_limit_l_min", leak_limit_l_min, "must be > 0");
  Rule(leak_window_s >= 0.1 && leak_window_s <= 10.0, "safety.leak_window_s", leak_window_s, "must be in [0.1, 10]");
  Rule(leak_time_s >= 0.0, "safety.leak_time_s", leak_time_s, "must be >= 0");
  Rule(vent_confirm_timeout_s > 0.0, "safety.vent_confirm_timeout_s", vent_confirm_timeout_s, "must be > 0");
  Rule(plc_watchdog_timeout_s > 0.0, "safety.plc_watchdog_timeout_s", plc_watchdog_timeout_s, "must be > 0 (the PLC must implement it)");
  Rule(watchdog_overshoot_budget_mm > 0.0, "safety.watchdog_overshoot_budget_mm", watchdog_overshoot_budget_mm, "must be > 0");
}

void IdentifyOptions::Check() const {
  Rule(min_s > 0.0, "identify.min_s", min_s, "must be > 0");
  Rule(settle_time_constants >= 1.0, "identify.settle_time_constants", settle_time_constants, "must be >= 1");
  Rule(max_s > min_s, "identify.max_s", max_s, "must be > identify.min_s");
  Rule(max_time_constant_s > 0.0, "identify.max_time_constant_s", max_time_constant_s, "must be > 0");
  Rule(max_dead_time_s >= 0.0, "identify.max_dead_time_s", max_dead_time_s, "must be >= 0");
  Rule(gain_tolerance > 0.0 && gain_tolerance < 1.0, "identify.gain_tolerance", gain_tolerance, "must be in (0, 1)");
  Rule(max_fit_rms_fraction > 0.0, "identify.max_fit_rms_fraction", max_fit_rms_fraction, "must be > 0");
  Rule(compliance_pressure_bar > 0.0, "identify.compliance_pressure_bar", compliance_pressure_bar, "must be > 0");
  Rule(max_compliance_l_per_bar > 0.0, "identify.max_compliance_l_per_bar", max_compliance_l_per_bar, "must be > 0");
}

void PressConfig::Check() const {
  modbus.Check();
  gauge.Check();
  map.Check();
  if (gauge.source == "modbus" && !map.Has("height"))
    throw Error("gauge.source = \"modbus\": the register map has no \"height\" register");
  Rule(die_diameter_mm > 0.0, "die.diameter_mm", die_diameter_mm, "must be > 0");
  Rule(cavity_volume_l >= 0.0, "die.cavity_volume_l", cavity_volume_l, "must be >= 0");
  Rule(water_bulk_modulus_mpa > 0.0, "die.water_bulk_modulus_mpa", water_bulk_modulus_mpa, "must be > 0");
  sheet().Check();
  material.Check();
  Rule(target_height_mm > 0.0 && target_height_mm < 0.5 * die_diameter_mm, "target_height_mm", target_height_mm,
       "must be in (0, die radius)");
  control.Check();
  safety.Check();
  identify.Check();
  Rule(identify.compliance_pressure_bar < safety.max_pressure_bar, "identify.compliance_pressure_bar", identify.compliance_pressure_bar,
       "must be below safety.max_pressure_bar");
  const BulgeModel model(material, sheet());
  Rule(target_height_mm < 0.95 * model.InstabilityHeightMm(), "target_height_mm", target_height_mm,
       "is beyond 95 % of the model's instability height " + Fixed(model.InstabilityHeightMm(), 1) + " mm: the sheet would burst");
}

namespace {

RegisterSpec ParseRegister(const std::string& name, const json& j) {
  RegisterSpec s;
  s.name = name;
  JsonReader sec = Section(j, "registers." + name);
  std::string type = "input", format, order = "ABCD";
  sec.Get("type", type);
  sec.Get("address", s.address);
  sec.Get("format", format);
  sec.Get("word_order", order);
  sec.Get("scale", s.scale);
  sec.Get("offset", s.offset);
  sec.Get("valid_min", s.valid_min);
  sec.Get("valid_max", s.valid_max);
  sec.Get("unit", s.unit);
  sec.Finish();
  if (!j.contains("address")) throw Error("registers." + name + ": missing \"address\"");
  try {
    s.type = ParseRegisterType(type);
    const bool bit = s.type == RegisterType::kCoil || s.type == RegisterType::kDiscrete;
    s.format = format.empty() ? (bit ? RegisterFormat::kBool : RegisterFormat::kU16) : ParseRegisterFormat(format);
    s.word_order = ParseWordOrder(order);
  } catch (const Error& e) {
    throw Error("registers." + name + "." + e.what());
  }
  return s;
}

}  // namespace

PressConfig ParsePressConfig(const std::string& text, const std::filesystem::path& source) {
  const std::string where = source.empty() ? std::string("press configuration") : source.string();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(where + ": not valid JSON (" + e.what() + ")");
  }
  PressConfig c;
  c.source = source;
  c.text = text;
  try {
    JsonReader top = Section(j, "config");
    if (top.Has("modbus")) ReadJsonObject(top.Raw("modbus"), "modbus", c.modbus);
    if (top.Has("gauge")) ReadJsonObject(top.Raw("gauge"), "gauge", c.gauge);
    if (top.Has("registers")) {
      const json& r = top.Raw("registers");
      if (!r.is_object()) throw Error("registers: must be an object of name -> register");
      for (auto it = r.begin(); it != r.end(); ++it) c.map.registers[it.key()] = ParseRegister(it.key(), it.value());
    } else {
      c.map = DefaultRegisterMap();
    }
    if (top.Has("die")) {
      JsonReader s = Section(top.Raw("die"), "die");
      s.Get("diameter_mm", c.die_diameter_mm);
      s.Get("cavity_volume_l", c.cavity_volume_l);
      s.Get("water_bulk_modulus_mpa", c.water_bulk_modulus_mpa);
      s.Finish();
    }
    if (top.Has("sheet")) {
      JsonReader s = Section(top.Raw("sheet"), "sheet");
      s.Get("thickness_mm", c.thickness_mm);
      if (s.Has("material") && s.Raw("material").is_object()) {
        c.material_name = "inline";
        c.material = ParseMaterial(s.Raw("material").dump(), "sheet.material");
      } else {
        s.Get("material", c.material_name);
        c.material = ResolveMaterial(c.material_name, source.empty() ? std::filesystem::path() : source.parent_path());
      }
      s.Finish();
    } else {
      c.material = ResolveMaterial(c.material_name);
    }
    top.Get("target_height_mm", c.target_height_mm);
    if (top.Has("control")) ReadJsonObject(top.Raw("control"), "control", c.control);
    if (top.Has("safety")) ReadJsonObject(top.Raw("safety"), "safety", c.safety);
    if (top.Has("identify")) ReadJsonObject(top.Raw("identify"), "identify", c.identify);
    top.Finish();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  try {
    c.Check();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return c;
}

void PressConfig::Override(const std::string& modbus_url, const std::string& gauge_device, double target_height) {
  if (!modbus_url.empty()) modbus.url = modbus_url;
  if (!gauge_device.empty()) {
    gauge.source = gauge_device == "modbus" ? "modbus" : "serial";
    if (gauge_device != "modbus") gauge.device = gauge_device;
  }
  if (target_height > 0) target_height_mm = target_height;
}

std::string PressConfig::GaugeName() const { return gauge.source == "serial" ? gauge.device : std::string("modbus"); }

PressConfig LoadPressConfig(const std::filesystem::path& path) {
  return ParsePressConfig(ReadFileBytes(path, "press configuration " + path.string()), path);
}

std::string DefaultPressConfigJson() {
  json regs = json::object();
  for (const auto& [name, s] : DefaultRegisterMap().registers) {
    json r = {{"type", ToString(s.type)}, {"address", s.address}, {"format", ToString(s.format)}, {"unit", s.unit}};
    if (RegisterCount(s.format) == 2) r["word_order"] = ToString(s.word_order);
    if (s.valid_min > -1e29) r["valid_min"] = s.valid_min;
    if (s.valid_max < 1e29) r["valid_max"] = s.valid_max;
    regs[name] = r;
  }
  json j = {{"modbus", {{"url", "tcp://127.0.0.1:1502"}, {"unit_id", 1}, {"timeout_ms", 100}, {"retries", 2}}},
            {"gauge", {{"source", "serial"}, {"device", "/dev/ttyUSB0"}, {"baud", 115200}, {"mode", "stream"},
                       {"regex", GaugeOptions{}.regex}, {"scale", 1.0}, {"offset_mm", 0.0}}},
            {"registers", regs},
            {"die", {{"diameter_mm", 1000.0}, {"cavity_volume_l", 40.0}}},
            {"sheet", {{"thickness_mm", 1.0}, {"material", "304"}}},
            {"target_height_mm", 120.0}};
  return j.dump(2) + "\n";
}

PressConfig DefaultPressConfig() {
  PressConfig c;
  c.map = DefaultRegisterMap();
  c.material = Stainless304();
  c.gauge.device = "/dev/ttyUSB0";
  c.text = DefaultPressConfigJson();
  return c;
}

}  // namespace anamorph::press
