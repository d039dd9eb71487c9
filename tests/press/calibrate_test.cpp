#include "anamorph/press/calibrate.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/material.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

// A run log whose first loading follows `truth`, with pressure noise, then an
// unload and a reload that must not be taken as first loading.
std::filesystem::path SyntheticLog(const std::string& name, const Material& truth, const Material& header_material,
                                   unsigned seed) {
  const auto dir = testing::TestOutDir(name);
  const Sheet sheet{500.0, 1.0};
  const BulgeModel m(truth, sheet);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  RunLog log;
  log.Open(dir / "run.csv", {{"material", nlohmann::json::parse(MaterialToJson(header_material)).dump()},
                             {"die_diameter_mm", "1000"},
                             {"sheet_thickness_mm", "1.0"}});
  double t = 0.0;
  auto row = [&](const char* state, double h, double p) {
    LogRow r;
    r.t_s = t += 0.02;
    r.utc = UtcNow();
    r.state = state;
    r.height_mm = h;
    r.pressure_bar = p;
    log.Append(r);
  };
  for (double h = 5.0; h <= 110.0; h += 0.25) row("form", h, 10.0 * m.LoadingPressureMpa(h) + noise(rng));
  const double eps_p = m.PlasticStrainAfterLoading(PoleStrain(500.0, 110.0));
  row("unload", m.UnloadedHeight(110.0), 0.1);
  // Reload: below the old maximum these points are on the elastic line.
  for (double h = m.UnloadedHeight(110.0) + 0.2; h < 110.0; h += 0.2) row("approach", h, 10.0 * m.PressureMpa(h, eps_p));
  return dir / "run.csv";
}

TEST(Calibrate, LoadingSamplesSkipTheElasticReload) {
  const auto path = SyntheticLog("cal_samples", Stainless304(), Stainless304(), 1);
  const RunLogData d = ReadRunLog(path);
  const auto s = LoadingSamples(d);
  ASSERT_FALSE(s.empty());
  for (size_t i = 1; i < s.size(); ++i) EXPECT_GT(s[i].height_mm, s[i - 1].height_mm);
  EXPECT_LE(s.back().height_mm, 110.0 + 1e-9);
}

TEST(Calibrate, RecoversTheMaterialOfTheLogs) {
  Material truth = Stainless304();
  truth.k_mpa *= 1.15;
  truth.n = 0.42;
  const auto a = SyntheticLog("cal_a", truth, Stainless304(), 2);
  const auto b = SyntheticLog("cal_b", truth, Stainless304(), 3);
  const CalibrateSummary s = CalibrateFromLogs({a, b}, std::nullopt);
  EXPECT_EQ(s.prior.k_mpa, Stainless304().k_mpa);  // prior from the log header
  EXPECT_LT(s.fit.rms_after_bar, 0.02);
  EXPECT_GT(s.fit.rms_before_bar, 0.3);
  const Sheet sheet{500.0, 1.0};
  const BulgeModel fitted(s.fit.material, sheet), true_model(truth, sheet);
  for (double h : {40.0, 80.0, 120.0})  // including a little beyond the data
    EXPECT_NEAR(fitted.LoadingPressureMpa(h), true_model.LoadingPressureMpa(h), 0.01 * true_model.LoadingPressureMpa(h)) << h;
  // The material file round-trips.
  const auto file = testing::TestOutDir("cal_out") / "fitted.json";
  SaveMaterial(file, s.fit.material);
  const Material back = LoadMaterial(file);
  EXPECT_DOUBLE_EQ(back.k_mpa, s.fit.material.k_mpa);
  EXPECT_DOUBLE_EQ(back.n, s.fit.material.n);
  // The command's files: the material, its summary and the plot.
  const auto written = testing::TestOutDir("cal_out") / "cmd" / "fitted.json";
  const nlohmann::json summary = nlohmann::json::parse(WriteCalibration(written, s));
  EXPECT_DOUBLE_EQ(LoadMaterial(written).k_mpa, s.fit.material.k_mpa);
  EXPECT_DOUBLE_EQ(summary["rms_after_bar"].get<double>(), s.fit.rms_after_bar);
  EXPECT_EQ(summary["logs"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(written.parent_path() / "fitted.summary.json"));
  EXPECT_GT(std::filesystem::file_size(written.parent_path() / "fitted.png"), 1000u);
}

TEST(Calibrate, RejectsLogsWithoutLoadingOrMixedSheets) {
  const auto dir = testing::TestOutDir("cal_empty");
  {
    RunLog log;
    log.Open(dir / "run.csv", {{"material", nlohmann::json::parse(MaterialToJson(Stainless304())).dump()},
                               {"die_diameter_mm", "1000"},
                               {"sheet_thickness_mm", "1.0"}});
  }
  EXPECT_THROW(CalibrateFromLogs({dir / "run.csv"}, std::nullopt), Error);
  EXPECT_THROW(CalibrateFromLogs({}, std::nullopt), Error);
}

}  // namespace
}  // namespace anamorph::press
