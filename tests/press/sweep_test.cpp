// The "done when" of the press controller, on the simulated press: plants it
// has never seen (a pump lag anywhere in 0.05-1.0 s, up to 0.2 s dead time,
// the true material +-20 % off the prior), drawn with seeds the defaults never
// use, and the corners of that box. The stock examples/press/press.json must
// form 120 mm to +-0.3 mm after springback, never above target + 0.1 mm.
#include <gtest/gtest.h>

#include <cstdio>
#include <future>
#include <vector>

#include "anamorph/press/controller.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

struct SweepCase {
  std::string name;
  SimulatedPressOptions plant;
};

std::vector<SweepCase> SweepCases(const PressConfig& c) {
  std::vector<SweepCase> cases;
  for (unsigned i = 0; i < 16; ++i) {
    const unsigned seed = 90001 + 7919 * i;
    cases.push_back({"seed" + std::to_string(seed), DrawPlant(c, seed)});
  }
  for (double lag : {0.05, 1.0})
    for (double dead : {0.0, 0.2})
      for (double off : {-0.2, 0.2}) {
        SimulatedPressOptions o = SimulatedPressFor(c, 1.0 + off);
        o.physics.pump_time_constant_s = lag;
        o.physics.pump_dead_time_s = dead;
        o.seed = 424242 + static_cast<unsigned>(cases.size());
        char name[64];
        std::snprintf(name, sizeof(name), "corner_lag%.2f_dead%.1f_k%+.0f", lag, dead, 100 * off);
        cases.push_back({name, o});
      }
  return cases;
}

TEST(Sweep, StockConfigFormsTheTargetOnPlantsItHasNeverSeen) {
  const PressConfig c = LoadPressConfig(testing::ExampleConfigPath());
  ASSERT_EQ(c.target_height_mm, 120.0);
  const std::vector<SweepCase> cases = SweepCases(c);
  // Two at a time: each run is independent and deterministic.
  std::vector<testing::SimRun> runs(cases.size());
  for (size_t i = 0; i < cases.size(); i += 2) {
    std::vector<std::future<testing::SimRun>> f;
    for (size_t j = i; j < std::min(cases.size(), i + 2); ++j)
      f.push_back(std::async(std::launch::async, [&, j] {
        RunOptions ro;
        ro.write_plot = false;
        return testing::RunSimulated(c, cases[j].plant, "sweep_" + cases[j].name, ro);
      }));
    for (size_t j = 0; j < f.size(); ++j) runs[i + j] = f[j].get();
  }
  double worst_error = 0.0, max_over = -1e9;
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& r = runs[i];
    const auto& p = cases[i].plant.physics;
    SCOPED_TRACE(cases[i].name + ": lag " + std::to_string(p.pump_time_constant_s) + " s, dead " + std::to_string(p.pump_dead_time_s) +
                 " s, K " + std::to_string(p.material.k_mpa) + " MPa");
    ASSERT_EQ(r.summary.state, "done") << (r.summary.faults.empty() ? r.summary.notes
                                                                    : r.summary.faults[0].code + ": " + r.summary.faults[0].message);
    const double truth = r.sim.physics.height_mm;  // the true vented (unloaded) height
    EXPECT_NEAR(truth, c.target_height_mm, 0.3);
    EXPECT_LE(truth, c.target_height_mm + 0.1);
    EXPECT_NEAR(r.summary.final_height_mm, truth, 0.1);  // the report agrees with the truth
    EXPECT_NEAR(r.summary.identification.pump.time_constant_s, p.pump_time_constant_s, 0.1 * p.pump_time_constant_s + 0.01);
    EXPECT_NEAR(r.summary.identification.pump.dead_time_s, p.pump_dead_time_s, 0.03);
    worst_error = std::max(worst_error, std::abs(truth - c.target_height_mm));
    max_over = std::max(max_over, truth - c.target_height_mm);
  }
  std::printf("sweep: %zu plants, worst |final - target| = %.3f mm, max final - target = %+.3f mm\n", cases.size(), worst_error, max_over);
}

}  // namespace
}  // namespace anamorph::press
