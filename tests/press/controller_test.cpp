#include "anamorph/press/controller.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "anamorph/press/bulge_model.h"
#include "anamorph/press/run_log.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

using testing::ExampleConfigPath;
using testing::RunAgainstSimulator;
using testing::SimOptionsFor;

void ExpectFormedToTarget(const testing::SimRun& r, double target) {
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.state, "done") << (s.faults.empty() ? s.notes : s.faults[0].code + ": " + s.faults[0].message);
  EXPECT_NEAR(s.final_height_mm, target, 0.5);
  EXPECT_NEAR(r.sim.physics.height_mm, target, 0.5);  // the true vented height
  ASSERT_FALSE(s.unloaded_heights_mm.empty());
  for (double h : s.unloaded_heights_mm) EXPECT_LE(h, target) << "irreversible overshoot";
  // The true plastic height never passed the target (the simulator's vented height is it).
  EXPECT_LE(r.sim.physics.height_mm, target) << "irreversible overshoot";
  EXPECT_LE(s.peak_pressure_bar, s.pressure_limit_bar);
  EXPECT_TRUE(r.sim.vent_open);
  // Outputs of the contract.
  EXPECT_TRUE(std::filesystem::exists(r.out / "run.csv"));
  EXPECT_TRUE(std::filesystem::exists(r.out / "run.png"));
  std::ifstream in(r.out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"target_height_mm", "final_height_mm", "max_height_mm", "peak_pressure_bar", "state", "faults",
                          "loop_rate_hz", "loop_period_p99_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["state"], "done");
}

TEST(Controller, FormsTargetOverTcpWithMaterial15PercentOff) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  SimulatorOptions so = SimOptionsFor(c, 1.15);
  so.gauge_noise_mm = 0.05;
  const auto r = RunAgainstSimulator(c, so, "form_tcp");
  ExpectFormedToTarget(r, 120.0);
  EXPECT_GT(r.summary.loop_rate_hz, 45.0);
  EXPECT_TRUE(r.summary.fitted);
  // The refit predicts the true forming pressure at the target much better than the prior.
  const BulgeModel truth(so.physics.material, c.sheet()), prior(c.material, c.sheet()),
      fitted(r.summary.fitted_material, c.sheet());
  const double p_true = truth.LoadingPressureMpa(122.0);
  EXPECT_NEAR(fitted.LoadingPressureMpa(122.0), p_true, 0.03 * p_true);
  EXPECT_GT(std::abs(prior.LoadingPressureMpa(122.0) - p_true), 0.1 * p_true);
}

}  // namespace
}  // namespace anamorph::press

namespace anamorph::press {
namespace {

TEST(Controller, FormsTargetOverRtuWithAnalogPressureAndSwappedWords) {
  // RTU at 115200 baud on a pty, the 4-20 mA example map (raw counts) and
  // every float in CDAB order: nothing in the controller assumes the default map.
  PressConfig c = LoadPressConfig(ExampleConfigPath("press_4-20mA.json"));
  for (auto& [name, spec] : c.map.registers)
    if (spec.format == RegisterFormat::kF32) spec.word_order = WordOrder::kCDAB;
  SimulatorOptions so = SimOptionsFor(c, 0.85);
  so.gauge_noise_mm = 0.05;
  const auto r = RunAgainstSimulator(c, so, "form_rtu", /*rtu=*/true);
  ExpectFormedToTarget(r, 120.0);
  EXPECT_GT(r.summary.loop_rate_hz, 45.0);
}

TEST(Controller, PumpCommandRespectsTheSlewLimit) {
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.safety.pump_slew_l_min_per_s = 300.0;
  c.target_height_mm = 40.0;
  const auto r = RunAgainstSimulator(c, SimOptionsFor(c), "slew");
  ASSERT_EQ(r.summary.state, "done");
  const RunLogData log = ReadRunLog(r.out / "run.csv");
  double max_rise = 0.0;
  for (size_t i = 1; i < log.rows.size(); ++i)
    max_rise = std::max(max_rise, log.rows[i].pump_command_l_min - log.rows[i - 1].pump_command_l_min);
  EXPECT_LE(max_rise, 300.0 / c.control.rate_hz + 1e-6);
  EXPECT_GT(max_rise, 0.5 * 300.0 / c.control.rate_hz);  // the ramp did run at the limit
}

}  // namespace
}  // namespace anamorph::press

namespace anamorph::press {
namespace {

TEST(Controller, HeightOverModbusAndTrappedAirPurged) {
  // The height comes from the PLC's `height` register instead of a serial
  // gauge, and 1 L of air under the sheet is purged through the open vent.
  PressConfig c = LoadPressConfig(ExampleConfigPath());
  c.gauge.source = "modbus";
  c.control.purge_volume_l = 1.5;
  c.target_height_mm = 40.0;
  SimulatorOptions so = SimOptionsFor(c, 1.15);
  so.physics.trapped_air_l = 1.0;
  so.gauge_pty = false;
  const auto r = RunAgainstSimulator(c, so, "modbus_gauge");
  ExpectFormedToTarget(r, 40.0);
  EXPECT_NEAR(r.sim.physics.air_l, 0.0, 1e-9);
}

}  // namespace
}  // namespace anamorph::press
