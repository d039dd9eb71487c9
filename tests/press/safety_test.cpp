// Every injected fault of the simulator, and every safety limit of the
// controller, ends in the vented safe state, latched, logged with its cause,
// with the pressure never above the configured maximum.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/controller.h"
#include "anamorph/press/run_log.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

using testing::ExampleConfigPath;
using testing::RunAgainstSimulator;
using testing::SimOptionsFor;

struct FaultCase {
  std::string fault;                 // simulator fault spec
  std::vector<std::string> expected;  // any of these fault codes
};

void ExpectSafeStop(const testing::SimRun& r, const PressConfig& c, const std::vector<std::string>& expected) {
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "faulted");
  ASSERT_FALSE(s.faults.empty());
  const std::string code = s.faults[0].code;
  EXPECT_TRUE(std::find(expected.begin(), expected.end(), code) != expected.end())
      << "got " << code << ": " << s.faults[0].message;
  EXPECT_FALSE(s.faults[0].message.empty());
  // The valve is open at the end (commanded, or forced by the PLC watchdog).
  EXPECT_TRUE(r.sim.vent_open);
  EXPECT_LE(r.sim.max_pressure_bar, c.safety.max_pressure_bar);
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
  RunOptions again;
  again.out_dir = r.out;
  again.quiet = true;
  EXPECT_THROW(RunPress(c, again), Error);
}

void PrintTo(const FaultCase& f, std::ostream* os) { *os << f.fault; }

class InjectedFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(InjectedFault, EndsVentedLatchedAndLogged) {
  const FaultCase& f = GetParam();
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatorOptions so = SimOptionsFor(c, 1.15);
  so.faults.push_back(ParseFaultSpec(f.fault));
  std::string name = f.fault;
  for (char& ch : name) if (ch == '@' || ch == '=' || ch == '.') ch = '_';
  const auto r = RunAgainstSimulator(c, so, "fault_" + name);
  ASSERT_FALSE(r.sim.triggered.empty()) << "the fault never fired";
  ExpectSafeStop(r, c, f.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Simulator, InjectedFault,
    ::testing::Values(FaultCase{"gauge_stall@h=30", {"GAUGE_STALE"}},
                      FaultCase{"gauge_unplugged@h=30", {"GAUGE_UNPLUGGED"}},
                      FaultCase{"gauge_stuck@h=30", {"GAUGE_STUCK", "VERIFY"}},
                      FaultCase{"server_gone@h=30", {"MODBUS_CONNECTION", "MODBUS_TIMEOUT"}},
                      FaultCase{"slow_replies@h=30", {"MODBUS_TIMEOUT"}},
                      FaultCase{"exception_replies@h=30", {"MODBUS_EXCEPTION"}},
                      FaultCase{"leak@h=30", {"VERIFY", "PRESSURE_DROP"}},
                      FaultCase{"burst@h=30", {"PRESSURE_DROP", "HEIGHT_JUMP"}},
                      FaultCase{"stuck_pump@h=30", {"PUMP_FEEDBACK"}},
                      FaultCase{"broken_pressure_wire@h=30", {"SENSOR_RANGE"}},
                      FaultCase{"watchdog_ignored", {"WATCHDOG"}}),
    [](const ::testing::TestParamInfo<FaultCase>& info) {
      std::string n = info.param.fault.substr(0, info.param.fault.find('@'));
      return n;
    });

TEST(SafetyLimit, MaximumPressureIsNeverExceeded) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_pressure_bar = 5.0;  // forming to 120 mm needs about 9 bar
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c, 1.15), "max_pressure");
  ExpectSafeStop(r, c, {"MAX_PRESSURE"});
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
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c, 2.5), "instability");
  EXPECT_NEAR(r.summary.pressure_limit_bar, limit, 1e-9);
  ExpectSafeStop(r, c, {"MAX_PRESSURE"});
  EXPECT_LE(r.sim.max_pressure_bar, limit);
}

TEST(SafetyLimit, PressureRate) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_pressure_rate_bar_s = 0.05;  // the fill flow raises pressure faster than this
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c), "pressure_rate");
  ExpectSafeStop(r, c, {"PRESSURE_RATE"});
}

TEST(SafetyLimit, MaximumRunTime) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_run_time_s = 2.0;
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c), "run_time");
  ExpectSafeStop(r, c, {"RUN_TIME"});
  EXPECT_LT(r.summary.faults[0].t_s, 2.5);
}

TEST(SafetyLimit, OperatorStopVents) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatorOptions so = SimOptionsFor(c);
  so.tcp_url = "tcp://127.0.0.1:0";
  PressSimulator sim(so);
  sim.Start();
  c.modbus.url = sim.tcp_url();
  c.gauge.device = sim.gauge_device();
  std::atomic<bool> stop{false};
  RunOptions ro;
  ro.out_dir = testing::TestOutDir("operator_stop");
  ro.quiet = true;
  ro.stop = &stop;
  // Raise the stop flag (as the SIGINT handler does) once the dome is forming.
  std::thread raiser([&] {
    while (sim.Snapshot().physics.height_mm < 20.0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    stop = true;
  });
  const RunSummary s = RunPress(c, ro);
  raiser.join();
  const auto snap = sim.Snapshot();
  sim.Stop();
  ASSERT_EQ(s.state, "faulted");
  EXPECT_EQ(s.faults[0].code, "STOPPED");
  EXPECT_TRUE(snap.vent_open);
  EXPECT_LT(snap.physics.pressure_bar, 0.5);
}

TEST(SafetyLimit, ResetClearsTheLatch) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.max_run_time_s = 1.0;
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c), "reset");
  ASSERT_EQ(r.summary.state, "faulted");
  SimulatorOptions so = SimOptionsFor(c);
  PressSimulator sim(so);
  sim.Start();
  c.modbus.url = sim.tcp_url();
  c.gauge.device = sim.gauge_device();
  RunOptions ro;
  ro.out_dir = r.out;
  ro.quiet = true;
  EXPECT_THROW(RunPress(c, ro), Error);
  ro.reset = true;
  const RunSummary s = RunPress(c, ro);  // runs again (and times out again)
  sim.Stop();
  EXPECT_EQ(s.faults.at(0).code, "RUN_TIME");
}

}  // namespace
}  // namespace anamorph::press
