#include "anamorph/press/press_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "anamorph/mesh/error.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

using nlohmann::json;

json Example() {
  std::ifstream in(testing::ExampleConfigPath());
  return json::parse(in);
}

// The message of the anamorph::Error thrown by parsing `j`, or "" when it parses.
std::string ErrorOf(const json& j) {
  try {
    ParsePressConfig(j.dump(), testing::ExampleConfigPath());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PressConfig, ExamplesLoadAndMatchTheDefaultMap) {
  const PressConfig c = LoadPressConfig(testing::ExampleConfigPath());
  EXPECT_EQ(c.die_diameter_mm, 1000.0);
  EXPECT_EQ(c.target_height_mm, 120.0);
  EXPECT_EQ(c.material.k_mpa, Stainless304().k_mpa);
  const RegisterMap def = DefaultRegisterMap();
  ASSERT_EQ(c.map.registers.size(), def.registers.size());
  for (const auto& [name, spec] : def.registers) {
    const RegisterSpec& s = c.map.Get(name);
    EXPECT_EQ(s.type, spec.type) << name;
    EXPECT_EQ(s.address, spec.address) << name;
    EXPECT_EQ(s.format, spec.format) << name;
  }
  const PressConfig analog = LoadPressConfig(testing::ExampleConfigPath("press_4-20mA.json"));
  const RegisterSpec& p = analog.map.Get("pressure");
  EXPECT_NEAR(p.ToEngineering(6553.4), 0.0, 1e-3);    // 4 mA
  EXPECT_NEAR(p.ToEngineering(32767.0), 25.0, 1e-3);  // 20 mA
  EXPECT_LT(p.ToEngineering(0.0), p.valid_min);       // broken wire
  // The built-in default configuration parses too.
  EXPECT_NO_THROW(ParsePressConfig(DefaultPressConfigJson(), ""));
}

TEST(PressConfig, UnknownRegisterNameIsNamed) {
  json j = Example();
  j["registers"]["pump_speed"] = {{"type", "holding"}, {"address", 40}};
  const std::string e = ErrorOf(j);
  EXPECT_NE(e.find("registers.pump_speed: unknown register name"), std::string::npos) << e;
  EXPECT_NE(e.find("pump_command"), std::string::npos) << "lists the known names: " << e;
}

TEST(PressConfig, OverlappingAddressesAreNamed) {
  json j = Example();
  j["registers"]["pump_feedback"]["address"] = 1;  // pressure is f32 at 0..1
  const std::string e = ErrorOf(j);
  EXPECT_NE(e.find("overlaps"), std::string::npos) << e;
  EXPECT_NE(e.find("pressure"), std::string::npos) << e;
  EXPECT_NE(e.find("pump_feedback"), std::string::npos) << e;
  // The same address in different tables is fine.
  json k = Example();
  k["registers"]["watchdog"]["address"] = 7;  // holding 7 while watchdog_echo is input 7
  EXPECT_EQ(ErrorOf(k), "");
}

TEST(PressConfig, MissingPortAndBadUrls) {
  json j = Example();
  j["modbus"]["url"] = "tcp://127.0.0.1";
  EXPECT_NE(ErrorOf(j).find("missing port"), std::string::npos) << ErrorOf(j);
  j["modbus"]["url"] = "udp://127.0.0.1:502";
  EXPECT_NE(ErrorOf(j).find("unknown scheme"), std::string::npos);
  const ModbusEndpoint rtu = ParseModbusUrl("rtu:/dev/ttyUSB0?baud=19200&parity=E");
  EXPECT_EQ(rtu.kind, ModbusEndpoint::Kind::kRtu);
  EXPECT_EQ(rtu.device, "/dev/ttyUSB0");
  EXPECT_EQ(rtu.baud, 19200);
  EXPECT_EQ(rtu.parity, 'E');
  EXPECT_EQ(ParseModbusUrl("tcp://10.0.0.5:1502").port, 1502);
  EXPECT_THROW(ParseModbusUrl("rtu:/dev/ttyS0?speed=9600"), Error);
}

// Found by fuzzing: a huge or fractional number in an integer field was converted
// to int (undefined behaviour) instead of being refused.
TEST(PressConfig, IntegerFieldsRefuseFractionsAndOutOfRangeNumbers) {
  json j = Example();
  j["modbus"]["retries"] = 8.77778e108;
  EXPECT_NE(ErrorOf(j).find("modbus.retries = 8.77778e+108: must be a whole number"), std::string::npos) << ErrorOf(j);
  j["modbus"]["retries"] = 2.5;
  EXPECT_NE(ErrorOf(j).find("modbus.retries = 2.5: must be a whole number"), std::string::npos) << ErrorOf(j);
  j["modbus"]["retries"] = 4294967296LL;
  EXPECT_NE(ErrorOf(j).find("modbus.retries = 4294967296: out of range for this field"), std::string::npos) << ErrorOf(j);
  j["modbus"]["retries"] = "2";
  EXPECT_NE(ErrorOf(j).find("modbus.retries = \"2\": must be a number"), std::string::npos) << ErrorOf(j);
  j["modbus"]["retries"] = 2;
  EXPECT_EQ(ErrorOf(j), "");
}

TEST(PressConfig, CommandLineOverridesKeepWhatIsNotGiven) {
  PressConfig c = DefaultPressConfig();
  c.Override("", "", -1);
  EXPECT_EQ(c.modbus.url, "tcp://127.0.0.1:1502");
  EXPECT_EQ(c.GaugeName(), "/dev/ttyUSB0");
  EXPECT_DOUBLE_EQ(c.target_height_mm, 120.0);
  c.Override("tcp://10.0.0.5:502", "/dev/pts/3", 90);
  EXPECT_EQ(c.modbus.url, "tcp://10.0.0.5:502");
  EXPECT_EQ(c.gauge.source, "serial");
  EXPECT_EQ(c.GaugeName(), "/dev/pts/3");
  EXPECT_DOUBLE_EQ(c.target_height_mm, 90.0);
  c.Override("", "modbus", 0);
  EXPECT_EQ(c.gauge.source, "modbus");
  EXPECT_EQ(c.GaugeName(), "modbus");
  EXPECT_DOUBLE_EQ(c.target_height_mm, 90.0);
}

TEST(PressConfig, OtherMistakesNameFieldValueAndRule) {
  json j = Example();
  j["registers"].erase("watchdog");
  EXPECT_NE(ErrorOf(j).find("required register \"watchdog\" is missing"), std::string::npos);
  j = Example();
  j["registers"]["vent_valve"]["type"] = "input";
  EXPECT_NE(ErrorOf(j).find("registers.vent_valve.type = input: must be coil"), std::string::npos) << ErrorOf(j);
  j = Example();
  j["safety"]["max_pressure_bar"] = -1;
  EXPECT_NE(ErrorOf(j).find("safety.max_pressure_bar = -1: must be > 0"), std::string::npos) << ErrorOf(j);
  j = Example();
  j["control"]["rate_hz"] = 0;
  EXPECT_NE(ErrorOf(j).find("control.rate_hz = 0"), std::string::npos);
  j = Example();
  j["contol"] = json::object();
  EXPECT_NE(ErrorOf(j).find("unknown key \"contol\""), std::string::npos);
  j = Example();
  j["target_height_mm"] = 400;  // beyond the instability of a 1 mm sheet over 1 m
  EXPECT_NE(ErrorOf(j).find("target_height_mm"), std::string::npos);
  j = Example();
  j["gauge"]["device"] = "";
  EXPECT_NE(ErrorOf(j).find("gauge.device"), std::string::npos);
  j = Example();
  j["registers"]["pressure"]["word_order"] = "ABDC";
  EXPECT_NE(ErrorOf(j).find("registers.pressure.word_order"), std::string::npos) << ErrorOf(j);
  j = Example();
  j["sheet"]["material"] = "no_such_material.json";
  EXPECT_NE(ErrorOf(j).find("no_such_material.json"), std::string::npos);
}

TEST(PressConfig, ConfigErrorsStopBeforeAnythingMoves) {
  // A bad configuration is refused before any connection: a simulator that
  // would answer sees no request at all.
  PressConfig c = LoadPressConfig(testing::ExampleConfigPath());
  SimulatorOptions so = testing::SimOptionsFor(c);
  PressSimulator sim(so);
  sim.Start();
  c.modbus.url = sim.tcp_url();
  c.gauge.device = sim.gauge_device();
  c.control.max_flow_l_min = -5.0;
  RunOptions ro;
  ro.out_dir = testing::TestOutDir("config_error");
  ro.quiet = true;
  EXPECT_THROW(RunPress(c, ro), Error);
  const auto snap = sim.Snapshot();
  sim.Stop();
  EXPECT_EQ(snap.requests, 0);
  EXPECT_FALSE(std::filesystem::exists(ro.out_dir / "run.csv"));
}

}  // namespace
}  // namespace anamorph::press
