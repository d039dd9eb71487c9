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
  for (double h : s.unloaded_raw_mm) EXPECT_LE(h, target) << "irreversible overshoot";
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
