// The controller against the simulated press in simulated time (deterministic,
// independent of the machine's load), and against the wire simulator over
// real Modbus TCP/RTU and pty I/O.
#include "anamorph/press/controller.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <nlohmann/json.hpp>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/run_log.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

using testing::ExampleConfigPath;
using testing::RunAgainstSimulator;
using testing::RunSimulated;
using testing::SimOptionsFor;

// A PNG file (its signature) of the given size (its IHDR chunk).
void ExpectPng(const std::filesystem::path& path, unsigned width, unsigned height) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {0};
  ASSERT_TRUE(in.read(reinterpret_cast<char*>(b), sizeof(b))) << path;
  EXPECT_EQ(std::string(reinterpret_cast<char*>(b), 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(std::string(reinterpret_cast<char*>(b + 12), 4), "IHDR");
  EXPECT_EQ((b[16] << 24) | (b[17] << 16) | (b[18] << 8) | b[19], static_cast<int>(width));
  EXPECT_EQ((b[20] << 24) | (b[21] << 16) | (b[22] << 8) | b[23], static_cast<int>(height));
}

void ExpectFormedToTarget(const testing::SimRun& r, double target, double tolerance = 0.3) {
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "done") << (s.faults.empty() ? s.notes : s.faults[0].code + ": " + s.faults[0].message);
  EXPECT_EQ(s.ExitStatus(), kRunDone);
  EXPECT_NEAR(s.final_height_mm, target, tolerance);
  EXPECT_NEAR(r.sim.physics.height_mm, target, tolerance);  // the true vented height
  ASSERT_FALSE(s.unloaded_heights_mm.empty());
  // The true plastic height never passed the target (the simulator's vented height is it).
  EXPECT_LE(r.sim.physics.height_mm, target + 0.1) << "irreversible overshoot";
  EXPECT_LE(s.peak_pressure_bar, s.pressure_limit_bar);
  EXPECT_TRUE(r.sim.vent_open);
  EXPECT_TRUE(s.vent_confirmed());
  EXPECT_GE(s.vent_confirmed_t_s, s.vent_commanded_t_s);
  // Outputs of the contract.
  EXPECT_TRUE(std::filesystem::exists(r.out / "run.csv"));
  ExpectPng(r.out / "run.png", 900, 900);  // three 900 x 300 panels
  std::ifstream in(r.out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"target_height_mm", "final_height_mm", "max_height_mm", "peak_pressure_bar", "state", "faults", "loop_rate_hz",
                          "loop_period_p99_ms", "identification", "vent_commanded_t_s", "vent_confirmed_t_s", "exit_status"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["exit_status"], 0);
}

TEST(Controller, FormsTargetInSimulatedTimeWithMaterial15PercentOff) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c, 1.15);
  const auto r = RunSimulated(c, so, "sim_form");
  ExpectFormedToTarget(r, 120.0);
  EXPECT_NEAR(r.summary.loop.rate_hz, c.control.rate_hz, 1e-6);  // simulated time: every loop on time
  EXPECT_TRUE(r.summary.fitted);
  // The refit predicts the true forming pressure at the target much better than the prior.
  const BulgeModel truth(so.physics.material, c.sheet()), prior(c.material, c.sheet()), fitted(r.summary.fitted_material, c.sheet());
  const double p_true = truth.LoadingPressureMpa(122.0);
  EXPECT_NEAR(fitted.LoadingPressureMpa(122.0), p_true, 0.03 * p_true);
  EXPECT_GT(std::abs(prior.LoadingPressureMpa(122.0) - p_true), 0.1 * p_true);
}

TEST(Controller, SimulatedRunsAreDeterministic) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.target_height_mm = 50.0;
  SimulatedPressOptions so = SimulatedPressFor(c, 0.9);
  so.seed = 77;
  const auto a = RunSimulated(c, so, "sim_det_a");
  const auto b = RunSimulated(c, so, "sim_det_b");
  ASSERT_EQ(a.summary.state, "done");
  EXPECT_EQ(a.summary.final_height_mm, b.summary.final_height_mm);
  EXPECT_EQ(a.summary.loop.loops, b.summary.loop.loops);
  EXPECT_EQ(a.sim.physics.height_mm, b.sim.physics.height_mm);
  EXPECT_EQ(a.summary.identification.pump.time_constant_s, b.summary.identification.pump.time_constant_s);
}

TEST(Controller, IdentifiesASlowPumpAndWritesItDown) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.target_height_mm = 60.0;
  SimulatedPressOptions so = SimulatedPressFor(c, 1.1);
  so.physics.pump_time_constant_s = 0.8;
  so.physics.pump_dead_time_s = 0.15;
  so.physics.trapped_air_l = 0.3;
  const auto r = RunSimulated(c, so, "sim_identify");
  ExpectFormedToTarget(r, 60.0);
  const PlantIdentificationSummary& id = r.summary.identification;
  ASSERT_TRUE(id.pump.identified);
  EXPECT_NEAR(id.pump.time_constant_s, 0.8, 0.05);
  EXPECT_NEAR(id.pump.dead_time_s, 0.15, 0.03);
  EXPECT_NEAR(id.pump.gain, 1.0, 0.02);
  EXPECT_NEAR(id.pump.max_flow_l_min, c.control.max_flow_l_min, 8.0);
  // Water alone: cavity volume / bulk modulus = 40 L / 22000 bar.
  ASSERT_TRUE(id.compliance_identified);
  EXPECT_NEAR(id.compliance_l_per_bar, 40.0 / 22000.0, 0.01);
  // In the run log header and in summary.json.
  const RunLogData log = ReadRunLog(r.out / "run.csv");
  ASSERT_TRUE(log.header.count("identified_pump_time_constant_s"));
  EXPECT_NEAR(std::stod(log.header.at("identified_pump_time_constant_s")), id.pump.time_constant_s, 1e-3);
  ASSERT_TRUE(log.header.count("identified_compliance_l_per_bar"));
  std::ifstream in(r.out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["identification"]["pump_dead_time_s"].get<double>(), id.pump.dead_time_s, 1e-9);
}

void ExpectRefusedToForm(const testing::SimRun& r, const std::string& words) {
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "faulted");
  EXPECT_EQ(s.faults.at(0).code, "IDENTIFY");
  EXPECT_NE(s.faults[0].message.find("refusing to form"), std::string::npos) << s.faults[0].message;
  EXPECT_NE(s.faults[0].message.find(words), std::string::npos) << s.faults[0].message;
  EXPECT_EQ(s.ExitStatus(), kRunVented);
  EXPECT_TRUE(r.sim.vent_open);
}

TEST(Controller, RefusesToFormWithAPumpThatCannotDeliver) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c);
  so.physics.pump_max_l_min = 70.0;  // below the fill flow: the steady gain is 0.58
  const auto r = RunSimulated(c, so, "sim_weak_pump");
  ExpectRefusedToForm(r, "identify.gain_tolerance");
  EXPECT_LT(r.summary.max_height_mm, 5.0);  // before any forming
}

TEST(Controller, RefusesToFormWithAPumpTooSlowToStop) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c);
  so.physics.pump_time_constant_s = 3.0;
  c.identify.max_s = 20.0;
  const auto r = RunSimulated(c, so, "sim_slow_pump");
  ExpectRefusedToForm(r, "identify.max_time_constant_s");
}

TEST(Controller, RefusesToFormWithAirLeftUnderTheSheet) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatedPressOptions so = SimulatedPressFor(c);
  so.physics.trapped_air_l = 6.0;  // far more than the purge pushes out
  const auto r = RunSimulated(c, so, "sim_air");
  ExpectRefusedToForm(r, "identify.max_compliance_l_per_bar");
  EXPECT_GT(r.summary.identification.compliance_l_per_bar, c.identify.max_compliance_l_per_bar);
}

TEST(Controller, PumpCommandRespectsTheSlewLimit) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.pump_slew_l_min_per_s = 300.0;
  c.target_height_mm = 40.0;
  const auto r = RunSimulated(c, SimulatedPressFor(c), "sim_slew");
  ASSERT_EQ(r.summary.state, "done");
  const RunLogData log = ReadRunLog(r.out / "run.csv");
  double max_rise = 0.0;
  for (size_t i = 1; i < log.rows.size(); ++i)
    max_rise = std::max(max_rise, log.rows[i].pump_command_l_min - log.rows[i - 1].pump_command_l_min);
  EXPECT_LE(max_rise, 300.0 / c.control.rate_hz + 1e-3);
  EXPECT_GT(max_rise, 0.5 * 300.0 / c.control.rate_hz);  // the ramp did run at the limit
}

TEST(Controller, RefusesToStartWhenTheWatchdogCouldOvershoot) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.plc_watchdog_timeout_s = 0.3;  // 0.3 s x 400 L/min = 2 L: 5.1 mm on a flat 1000 mm sheet
  SimulatedPress press(SimulatedPressFor(c));
  RunOptions ro;
  ro.out_dir = testing::TestOutDir("watchdog_budget");
  ro.quiet = true;
  try {
    RunPress(c, ro, press);
    FAIL() << "started";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("safety.plc_watchdog_timeout_s"), std::string::npos) << m;
    EXPECT_NE(m.find("5.09 mm"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(ro.out_dir / "run.csv"));  // nothing moved, nothing written
  EXPECT_EQ(press.Snapshot().requests, 0);
  c.safety.watchdog_overshoot_budget_mm = 6.0;
  EXPECT_NO_THROW(CheckWatchdogBudget(c));
}

TEST(Controller, TrappedAirIsPurgedBeforeForming) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.control.purge_volume_l = 1.5;
  c.target_height_mm = 40.0;
  SimulatedPressOptions so = SimulatedPressFor(c, 1.15);
  so.physics.trapped_air_l = 1.0;
  const auto r = RunSimulated(c, so, "sim_air_purged");
  ExpectFormedToTarget(r, 40.0);
  EXPECT_NEAR(r.sim.physics.air_l, 0.0, 1e-9);
  EXPECT_LT(r.summary.identification.compliance_l_per_bar, 0.01);  // water again, once the air is out
}

// A busy machine, in simulated time: now and then the loop wakes late, or is
// held up between reading the press and writing the commands, while the
// plant, the PLC and the gauge run on. Seeded, so deterministic.
class LateLoop : public PressHardware {
 public:
  LateLoop(SimulatedPress& press, unsigned seed, double max_late_s) : press_(press), rng_(seed), max_late_s_(max_late_s) {}
  IoStatus Open() override { return press_.Open(); }
  PressState Read() override {
    PressState s = press_.Read();
    press_.WaitUntil(press_.Now() + Late());  // descheduled after the read
    return s;
  }
  IoStatus Write(const PressCommand& command) override { return press_.Write(command); }
  void Close() override { press_.Close(); }
  double Now() const override { return press_.Now(); }
  void WaitUntil(double t_s) override { press_.WaitUntil(t_s + Late()); }  // woken late
  bool RealTime() const override { return false; }
  void OnFault() override { press_.OnFault(); }
  long transactions() const override { return press_.transactions(); }
  long failures() const override { return press_.failures(); }
  std::string Describe() const override { return "late loop on " + press_.Describe(); }
  long late_loops = 0;

 private:
  double Late() {
    if (u_(rng_) >= 0.1) return 0.0;  // one call in ten
    ++late_loops;
    return max_late_s_ * u_(rng_);
  }
  SimulatedPress& press_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  double max_late_s_;
};

// The gauge's samples carry the times they were taken, so a late loop makes
// the run later, not less accurate: the same target, never above it.
TEST(Controller, LateLoopsOnABusyMachineDoNotChangeTheResult) {
  struct Case {
    double lag, dead;
    bool bare;  // a PLC without the pump totaliser and the inlet valve
  };
  for (const Case& k : {Case{0.06, 0.0, false}, Case{0.5, 0.1, false}, Case{0.5, 0.15, true}}) {
    const double lag = k.lag;
    SCOPED_TRACE(::testing::Message() << "lag " << k.lag << " s, dead time " << k.dead << " s" << (k.bare ? ", no totaliser, no inlet valve" : ""));
    PressConfig c = LoadPressConfig(ExampleConfigPath());
    if (k.bare) {
      c.map.registers.erase("volume");
      c.map.registers.erase("inlet_valve");
    }
    SimulatedPressOptions so = SimulatedPressFor(c, 1.15);
    so.physics.pump_time_constant_s = lag;
    so.physics.pump_dead_time_s = k.dead;
    so.seed = 5150;
    SimulatedPress press(so);
    LateLoop busy(press, 77, 0.08);  // up to 4 periods late (the PLC's watchdog is 0.3 s)
    RunOptions ro;
    ro.out_dir = testing::TestOutDir("late_loop_" + std::to_string(static_cast<int>(lag * 100)) + (k.bare ? "_bare" : ""));
    ro.quiet = true;
    ro.write_plot = false;
    const RunSummary s = RunPress(c, ro, busy);
    ASSERT_EQ(s.state, "done") << (s.faults.empty() ? s.notes : s.faults[0].code + ": " + s.faults[0].message);
    EXPECT_GT(busy.late_loops, 100);
    EXPECT_GT(s.loop.max_ms, 1000.0 / c.control.rate_hz + 40.0);  // the loop was late
    const double truth = press.Snapshot().physics.height_mm;
    EXPECT_NEAR(truth, c.target_height_mm, 0.3);
    EXPECT_LE(truth, c.target_height_mm + 0.1);
    EXPECT_NEAR(s.final_height_mm, truth, 0.1);
    EXPECT_NEAR(s.identification.pump.time_constant_s, lag, 0.1 * lag + 0.01);
  }
}

// A gauge reader held up on a busy machine while the gauge's lines are lost
// (a USB adapter's buffer overflows; on one machine, the simulator's gauge
// thread stalls too): the line that waited in the buffer is read, and stamped,
// only after the stall, just before the first line sent after it. Between the
// two the dome rose for the whole stall. Seeded, in simulated time.
class StalledGaugeReader : public PressHardware {
 public:
  StalledGaugeReader(SimulatedPress& press, unsigned seed, double max_stall_s) : press_(press), rng_(seed), max_stall_s_(max_stall_s) {}
  IoStatus Open() override { return press_.Open(); }
  PressState Read() override {
    PressState s = press_.Read();
    if (held_) {  // the waiting line, then those sent after the reader woke
      s.height_samples.insert(s.height_samples.begin(), *held_);
      held_.reset();
    }
    if (s.height_samples.size() >= 2 && u_(rng_) < 0.05) {
      // The newest line waits in the buffer from the previous one's read on;
      // the reader sleeps, and the lines sent meanwhile are lost.
      GaugeSample waiting = s.height_samples.back();
      s.height_samples.pop_back();
      waiting.t_earliest_s = s.height_samples.back().t_s;
      s.height = s.height_samples.back();
      press_.WaitUntil(press_.Now() + max_stall_s_ * (0.5 + 0.5 * u_(rng_)));
      press_.Read();  // the lost lines (and one more PLC transaction)
      waiting.t_s = press_.Now();  // read when the reader wakes
      held_ = waiting;
      ++stalls;
    }
    return s;
  }
  IoStatus Write(const PressCommand& command) override { return press_.Write(command); }
  void Close() override { press_.Close(); }
  double Now() const override { return press_.Now(); }
  void WaitUntil(double t_s) override { press_.WaitUntil(t_s); }
  bool RealTime() const override { return false; }
  void OnFault() override { press_.OnFault(); }
  long transactions() const override { return press_.transactions(); }
  long failures() const override { return press_.failures(); }
  std::string Describe() const override { return "stalled gauge reader on " + press_.Describe(); }
  long stalls = 0;

 private:
  SimulatedPress& press_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  double max_stall_s_;
  std::optional<GaugeSample> held_;
};

// The height-jump check measures a step over the longest the two samples can
// be apart, so a late-read line is no burst; a real burst still is.
TEST(Controller, ALateReadGaugeLineIsNoHeightJump) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.gauge_max_age_ms = 1000.0;  // the stalls below are up to 0.6 s
  for (const bool burst : {false, true}) {
    SCOPED_TRACE(burst ? "with a burst at 60 mm" : "no fault");
    SimulatedPressOptions so = SimulatedPressFor(c, 0.9);
    so.seed = 2718;
    so.watchdog_timeout_s = 2.0;  // the PLC outlasts the stalls
    if (burst) so.faults.push_back(FaultSpec{"burst", -1.0, 60.0});
    SimulatedPress press(so);
    StalledGaugeReader stalled(press, 31, 0.6);
    RunOptions ro;
    ro.out_dir = testing::TestOutDir(burst ? "stalled_gauge_burst" : "stalled_gauge");
    ro.quiet = true;
    ro.write_plot = false;
    const RunSummary s = RunPress(c, ro, stalled);
    EXPECT_GT(stalled.stalls, 5);
    if (burst) {
      ASSERT_FALSE(s.faults.empty());
      EXPECT_TRUE(s.faults[0].code == "HEIGHT_JUMP" || s.faults[0].code == "PRESSURE_DROP") << s.faults[0].code;
      EXPECT_TRUE(press.Snapshot().vent_open);
      continue;
    }
    ASSERT_EQ(s.state, "done") << (s.faults.empty() ? s.notes : s.faults[0].code + ": " + s.faults[0].message);
    const double truth = press.Snapshot().physics.height_mm;
    EXPECT_NEAR(truth, c.target_height_mm, 0.3);
    EXPECT_LE(truth, c.target_height_mm + 0.1);
  }
}

// --- the real I/O: Modbus TCP and RTU, the gauge on a pty, in wall time ---

// These tests are about the I/O paths, not about precision (the simulated
// tests above, and the sweep) or about deadlines on a busy machine: a short
// run of one stroke (a 30 mm dome, its first stop at 80 %, done within 8 mm
// of the target: the 6 mm left cover a loop held up for 0.3 s at full flow,
// which a machine loaded four times over does to a 50 Hz loop), a purge and
// a deceleration as short as the simulator's 60 ms pump allows, and generous
// limits on the gauge's age and on a Modbus reply. Every gauge line
// and every register carries the time it was taken, so a loaded machine makes
// the run late, not wrong.
constexpr double kWireTarget = 30.0;

PressConfig WireConfig(const std::string& file) {
  PressConfig c = LoadPressConfig(ExampleConfigPath(file));
  c.target_height_mm = kWireTarget;
  c.control.first_stop_fraction = 0.8;
  c.control.tolerance_mm = 8.0;
  c.identify.min_s = 0.5;
  c.identify.compliance_pressure_bar = 0.5;  // a 28 mm dome of the softer sheet needs about 1 bar
  c.control.decel_time_s = 0.4;  // still more than control.decel_lag_factor x the pump's lag
  // A busy machine can hold the simulator up for a second: these tests prove the
  // I/O path. Staleness itself is tested on the simulated press.
  c.safety.gauge_max_age_ms = 2500.0;
  c.modbus.timeout_ms = 500;
  return c;
}

SimulatorOptions WireSimulator(const PressConfig& c, double k_scale) {
  SimulatorOptions so = SimOptionsFor(c, k_scale);
  so.watchdog_timeout_ms = 2000.0;  // above the retries of a slow transaction
  return so;
}

// One stroke, below the target and never above it, and the report agrees
// with the simulator's true vented height: the measurements came through.
void ExpectFormedOverTheWire(const testing::SimRun& r) {
  ExpectFormedToTarget(r, kWireTarget, 8.0);
  EXPECT_EQ(r.summary.steps, 0);
  EXPECT_GT(r.sim.physics.height_mm, 0.7 * kWireTarget);
  EXPECT_NEAR(r.summary.final_height_mm, r.sim.physics.height_mm, 0.2);
  EXPECT_TRUE(r.summary.identification.pump.identified);
  EXPECT_NEAR(r.summary.identification.pump.time_constant_s, 0.06, 0.03);
  EXPECT_TRUE(r.summary.identification.compliance_identified);
}

TEST(ControllerWire, FormsOverTcpWithTheSerialGauge) {
  const PressConfig c = WireConfig("press.json");
  const auto r = RunAgainstSimulator(c, WireSimulator(c, 1.15), "form_tcp");
  ExpectFormedOverTheWire(r);
  EXPECT_GT(r.summary.modbus_transactions, 100);
  EXPECT_EQ(r.summary.modbus_failures, 0);
}

TEST(ControllerWire, FormsOverRtuWithAnalogPressureSwappedWordsAndTheHeightRegister) {
  // RTU at 115200 baud on a pty, the 4-20 mA example map (raw counts), every
  // float in CDAB order, and the height from the PLC's `height` register
  // instead of a serial gauge: nothing in the controller assumes the default map.
  PressConfig c = WireConfig("press_4-20mA.json");
  for (auto& [name, spec] : c.map.registers)
    if (spec.format == RegisterFormat::kF32) spec.word_order = WordOrder::kCDAB;
  c.gauge.source = "modbus";
  SimulatorOptions so = WireSimulator(c, 0.85);
  so.gauge_pty = false;
  const auto r = RunAgainstSimulator(c, so, "form_rtu", /*rtu=*/true);
  ExpectFormedOverTheWire(r);
}

}  // namespace
}  // namespace anamorph::press
