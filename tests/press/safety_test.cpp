// Every injected fault, and every safety limit of the controller, ends in the
// vented safe state, latched, logged with its cause, with the pressure never
// above the configured maximum, and the exit status honest about the vent:
// 3 once the vent is confirmed, 4 when it is not. On the simulated press in
// simulated time; the faults of the real I/O also over Modbus TCP and ptys.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/controller.h"
#include "anamorph/press/run_log.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

using testing::ExampleConfigPath;
using testing::RunAgainstSimulator;
using testing::RunSimulated;
using testing::SimOptionsFor;

struct FaultCase {
  std::string fault;                  // simulator fault spec
  std::vector<std::string> expected;  // any of these fault codes
  int exit_status = kRunVented;
};

void ExpectSafeStop(const testing::SimRun& r, const PressConfig& c, const std::vector<std::string>& expected, int exit_status) {
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "faulted");
  ASSERT_FALSE(s.faults.empty());
  const std::string code = s.faults[0].code;
  EXPECT_TRUE(std::find(expected.begin(), expected.end(), code) != expected.end()) << "got " << code << ": " << s.faults[0].message;
  EXPECT_FALSE(s.faults[0].message.empty());
  // The valve is open at the end (commanded, or forced by the PLC watchdog).
  EXPECT_TRUE(r.sim.vent_open);
  EXPECT_LE(r.sim.max_pressure_bar, c.safety.max_pressure_bar);
  // The exit status says whether the vent was confirmed, and the summary when.
  EXPECT_EQ(s.ExitStatus(), exit_status) << s.vent_not_confirmed;
  EXPECT_NEAR(s.vent_commanded_t_s, s.faults[0].t_s, 1e-9);
  if (exit_status == kRunVented) {
    EXPECT_GE(s.vent_confirmed_t_s, s.vent_commanded_t_s);
    EXPECT_TRUE(s.vent_not_confirmed.empty());
  } else {
    EXPECT_LT(s.vent_confirmed_t_s, 0.0);
    EXPECT_EQ(s.vent_not_confirmed.rfind("FAULT \xe2\x80\x94 VENT NOT CONFIRMED: " + code, 0), 0u) << s.vent_not_confirmed;
  }
  std::ifstream in(r.out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["exit_status"], exit_status);
  EXPECT_EQ(j["vent_confirmed"], exit_status == kRunVented);
  // Logged with its cause: the row of the fault names it and commands the vent.
  const RunLogData log = ReadRunLog(r.out / "run.csv");
  bool found = false;
  for (const auto& row : log.rows)
    if (row.fault == code) {
      found = true;
      EXPECT_EQ(row.state, "faulted");
      EXPECT_EQ(row.vent_command, 1);
      EXPECT_EQ(row.pump_command_l_min, 0.0);
    }
  EXPECT_TRUE(found) << "no log row with fault " << code;
  EXPECT_EQ(log.rows.back().state, "faulted");
  // Latched: a new run in the same folder refuses to start without a reset.
  SimulatedPress again_press(SimulatedPressFor(c));
  RunOptions again;
  again.out_dir = r.out;
  again.quiet = true;
  EXPECT_THROW(RunPress(c, again, again_press), Error);
}

void PrintTo(const FaultCase& f, std::ostream* os) { *os << f.fault; }

std::string DirName(std::string s) {
  for (char& ch : s)
    if (ch == '@' || ch == '=' || ch == '.') ch = '_';
  return s;
}

class InjectedFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(InjectedFault, EndsVentedLatchedAndLogged) {
  const FaultCase& f = GetParam();
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c, 1.15);
  so.seed = 31337;
  so.faults.push_back(ParseFaultSpec(f.fault));
  const auto r = RunSimulated(c, so, "fault_" + DirName(f.fault));
  ASSERT_FALSE(r.sim.triggered.empty()) << "the fault never fired";
  ExpectSafeStop(r, c, f.expected, f.exit_status);
  if (f.exit_status == kRunVentNotConfirmed) {
    // The host could not confirm it, but the PLC's watchdog did vent the press.
    EXPECT_TRUE(r.sim.watchdog_tripped);
    EXPECT_LT(r.sim.physics.pressure_bar, 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Simulated, InjectedFault,
    ::testing::Values(FaultCase{"gauge_stall@h=30", {"GAUGE_STALE"}}, FaultCase{"gauge_unplugged@h=30", {"GAUGE_UNPLUGGED"}},
                      FaultCase{"gauge_stuck@h=30", {"GAUGE_STUCK", "LEAK"}}, FaultCase{"leak@h=30", {"LEAK"}},
                      FaultCase{"burst@h=30", {"PRESSURE_DROP", "HEIGHT_JUMP"}}, FaultCase{"stuck_pump@h=30", {"PUMP_FEEDBACK"}},
                      FaultCase{"broken_pressure_wire@h=30", {"SENSOR_RANGE"}}, FaultCase{"watchdog_ignored", {"WATCHDOG"}},
                      FaultCase{"server_gone@h=30", {"MODBUS_CONNECTION"}, kRunVentNotConfirmed},
                      FaultCase{"slow_replies@h=30", {"MODBUS_TIMEOUT"}, kRunVentNotConfirmed},
                      FaultCase{"exception_replies@h=30", {"MODBUS_EXCEPTION"}, kRunVentNotConfirmed},
                      FaultCase{"modbus_frozen@h=30", {"MODBUS_TIMEOUT"}, kRunVentNotConfirmed}),
    [](const ::testing::TestParamInfo<FaultCase>& info) { return info.param.fault.substr(0, info.param.fault.find('@')); });

// A 30 L/min leak is found by the volume balance within 2 s, at any stage of a stroke.
TEST(FaultTiming, ThirtyLitrePerMinuteLeakWithinTwoSeconds) {
  const PressConfig c = LoadPressConfig(ExampleConfigPath());
  for (const char* at : {"leak@h=45", "leak@h=80", "leak@h=112"}) {
    SCOPED_TRACE(at);
    SimulatedPressOptions so = SimulatedPressFor(c, 0.9);
    so.physics.leak_l_min = 30.0;
    so.faults.push_back(ParseFaultSpec(at));
    RunOptions ro;
    double t_fired = -1.0;
    SimulatedPress press(so);
    ro.on_row = [&](const LogRow&) {
      if (t_fired < 0.0 && !press.Snapshot().triggered.empty()) t_fired = press.Now();
    };
    ro.out_dir = testing::TestOutDir(std::string("leak_timing_") + DirName(at));
    ro.quiet = true;
    ro.write_plot = false;
    const RunSummary s = RunPress(c, ro, press);
    ASSERT_GE(t_fired, 0.0);
    ASSERT_EQ(s.state, "faulted");
    EXPECT_EQ(s.faults[0].code, "LEAK") << s.faults[0].message;
    EXPECT_LT(s.faults[0].t_s - t_fired, 2.0);
    EXPECT_EQ(s.ExitStatus(), kRunVented);
  }
}

// A pump that stops following its command is found within 1 s of the
// command departing from where it stuck.
TEST(FaultTiming, StuckPumpWithinOneSecond) {
  const PressConfig c = LoadPressConfig(ExampleConfigPath());
  for (const char* at : {"stuck_pump@h=30", "stuck_pump@h=100"}) {
    SCOPED_TRACE(at);
    SimulatedPressOptions so = SimulatedPressFor(c);
    so.physics.pump_time_constant_s = 0.4;
    so.faults.push_back(ParseFaultSpec(at));
    SimulatedPress press(so);
    double stuck_flow = -1.0, t_departed = -1.0;
    const double tol = c.safety.pump_feedback_tolerance_l_min;
    RunOptions ro;
    ro.on_row = [&](const LogRow& row) {
      if (stuck_flow < 0.0 && !press.Snapshot().triggered.empty()) stuck_flow = press.Snapshot().physics.pump_flow_l_min;
      // The command has moved further from the stuck flow than the tolerance.
      if (stuck_flow >= 0.0 && t_departed < 0.0 && std::abs(row.pump_command_l_min - stuck_flow) > tol) t_departed = row.t_s;
    };
    ro.out_dir = testing::TestOutDir(std::string("stuck_timing_") + DirName(at));
    ro.quiet = true;
    ro.write_plot = false;
    const RunSummary s = RunPress(c, ro, press);
    ASSERT_EQ(s.state, "faulted");
    EXPECT_EQ(s.faults[0].code, "PUMP_FEEDBACK") << s.faults[0].message;
    ASSERT_GE(t_departed, 0.0);
    EXPECT_LT(s.faults[0].t_s - t_departed, 1.0);
  }
}

// Modbus frozen mid-forming: the host cannot confirm the vent (exit 4), and
// the PLC's watchdog limits what the pump adds to the configured budget.
TEST(FaultTiming, FrozenModbusOvershootStaysWithinTheWatchdogBudget) {
  const PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c);
  so.faults.push_back(ParseFaultSpec("modbus_frozen@h=60"));
  SimulatedPress press(so);
  RunOptions ro;
  double h_fired = -1.0;
  ro.on_row = [&](const LogRow&) {
    if (h_fired < 0.0 && !press.Snapshot().triggered.empty()) h_fired = press.Snapshot().physics.height_mm;
  };
  ro.out_dir = testing::TestOutDir("frozen_budget");
  ro.quiet = true;
  const RunSummary s = RunPress(c, ro, press);
  ASSERT_GE(h_fired, 60.0);
  EXPECT_EQ(s.ExitStatus(), kRunVentNotConfirmed);
  EXPECT_NE(s.vent_not_confirmed.find("last good PLC read"), std::string::npos) << s.vent_not_confirmed;
  EXPECT_LE(press.Snapshot().physics.max_height_mm - h_fired, c.safety.watchdog_overshoot_budget_mm);
  EXPECT_TRUE(press.Snapshot().watchdog_tripped || press.Snapshot().vent_open);
}

TEST(SafetyLimit, MaximumPressureIsNeverExceeded) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_pressure_bar = 5.0;  // forming to 120 mm needs about 9 bar
  const auto r = RunSimulated(c, SimulatedPressFor(c, 1.15), "max_pressure");
  ExpectSafeStop(r, c, {"MAX_PRESSURE"}, kRunVented);
  EXPECT_LE(r.sim.max_pressure_bar, 5.0);
  EXPECT_GT(r.sim.max_pressure_bar, 4.0);  // it did get close: the limit, not something else, stopped it
}

TEST(SafetyLimit, MarginBelowTheModelInstabilityPressure) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_pressure_bar = 100.0;
  c.safety.max_pressure_rate_bar_s = 40.0;  // the far stiffer sheet pressurises faster than planned: not under test here
  const BulgeModel prior(c.material, c.sheet());
  const double limit = (1.0 - c.safety.instability_margin) * 10.0 * prior.InstabilityPressureMpa();
  // A sheet far stronger than the prior needs more than the model's maximum pressure.
  const auto r = RunSimulated(c, SimulatedPressFor(c, 2.5), "instability");
  EXPECT_NEAR(r.summary.pressure_limit_bar, limit, 1e-9);
  ExpectSafeStop(r, c, {"MAX_PRESSURE"}, kRunVented);
  EXPECT_LE(r.sim.max_pressure_bar, limit);
}

TEST(SafetyLimit, PressureRate) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_pressure_rate_bar_s = 0.05;  // the fill flow raises pressure faster than this
  const auto r = RunSimulated(c, SimulatedPressFor(c), "pressure_rate");
  ExpectSafeStop(r, c, {"PRESSURE_RATE"}, kRunVented);
}

TEST(SafetyLimit, MaximumRunTime) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_run_time_s = 2.0;
  const auto r = RunSimulated(c, SimulatedPressFor(c), "run_time");
  ExpectSafeStop(r, c, {"RUN_TIME"}, kRunVented);
  EXPECT_LT(r.summary.faults[0].t_s, 2.0 + 1.5 / c.control.rate_hz);
}

TEST(SafetyLimit, OperatorStopVents) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  std::atomic<bool> stop{false};
  RunOptions ro;
  ro.stop = &stop;
  // Raise the stop flag (as the SIGINT handler does) once the dome is forming.
  ro.on_row = [&](const LogRow& row) {
    if (row.height_mm >= 20.0 && row.state == "form") stop = true;
  };
  const auto r = RunSimulated(c, SimulatedPressFor(c), "operator_stop", ro);
  ExpectSafeStop(r, c, {"STOPPED"}, kRunVented);
  EXPECT_LT(r.sim.physics.pressure_bar, 0.5);
}

TEST(SafetyLimit, ResetClearsTheLatch) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_run_time_s = 1.0;
  const auto r = RunSimulated(c, SimulatedPressFor(c), "reset");
  ASSERT_EQ(r.summary.state, "faulted");
  SimulatedPress press(SimulatedPressFor(c));
  RunOptions ro;
  ro.out_dir = r.out;
  ro.quiet = true;
  EXPECT_THROW(RunPress(c, ro, press), Error);
  ro.reset = true;
  const RunSummary s = RunPress(c, ro, press);  // runs again (and times out again)
  EXPECT_EQ(s.faults.at(0).code, "RUN_TIME");
}

// --- the faults of the real I/O, over Modbus TCP and the gauge pty ---

class WireFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(WireFault, EndsVentedWithTheHonestExitStatus) {
  const FaultCase& f = GetParam();
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  // Generous timing limits: these tests are about the I/O paths, not about a busy machine.
  c.safety.gauge_max_age_ms = 1000.0;
  c.safety.watchdog_echo_timeout_s = 1.5;
  c.safety.vent_confirm_timeout_s = 1.0;
  SimulatorOptions so = SimOptionsFor(c);
  so.watchdog_timeout_ms = 600.0;
  so.faults.push_back(ParseFaultSpec(f.fault));
  const auto r = RunAgainstSimulator(c, so, "wire_fault_" + DirName(f.fault));
  ASSERT_FALSE(r.sim.triggered.empty()) << "the fault never fired";
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "faulted");
  EXPECT_TRUE(std::find(f.expected.begin(), f.expected.end(), s.faults[0].code) != f.expected.end())
      << "got " << s.faults[0].code << ": " << s.faults[0].message;
  EXPECT_EQ(s.ExitStatus(), f.exit_status) << s.vent_not_confirmed;
  EXPECT_TRUE(r.sim.vent_open);  // commanded, or forced by the PLC's watchdog
}

INSTANTIATE_TEST_SUITE_P(
    Tcp, WireFault,
    ::testing::Values(FaultCase{"gauge_unplugged@t=1.2", {"GAUGE_UNPLUGGED"}},
                      FaultCase{"server_gone@t=1.2", {"MODBUS_CONNECTION", "MODBUS_TIMEOUT"}, kRunVentNotConfirmed},
                      FaultCase{"exception_replies@t=1.2", {"MODBUS_EXCEPTION"}, kRunVentNotConfirmed},
                      FaultCase{"modbus_frozen@t=1.2", {"MODBUS_TIMEOUT"}, kRunVentNotConfirmed}),
    [](const ::testing::TestParamInfo<FaultCase>& info) { return info.param.fault.substr(0, info.param.fault.find('@')); });

}  // namespace
}  // namespace anamorph::press
