// `anamorph demo` end to end: press against the simulator (Modbus TCP on
// loopback, gauge on a pty), virtual scans, scan fit, deflectometry of the
// polished mirror on a simulated rig, sculpt, optimize, fab
// and the report; the numbers in its JSON are checked, then the report is
// opened in headless chromium.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <regex>

#include "headless_chromium.h"
#include "run_command.h"
#include "test_support.h"

namespace anamorph {
namespace {

namespace fs = std::filesystem;

TEST(Demo, RunsTheWholeLoopAndItsReportLoadsInABrowser) {
  const fs::path dir = test_support::AbsentOutputDir("e2e", "demo");
  const auto r = apps::testing::RunAnamorph("demo --out " + dir.string() + " --quiet --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out);

  // Press: the dome height after springback within the controller's tolerance.
  EXPECT_EQ(d["press"]["state"], "done");
  EXPECT_NEAR(d["press"]["final_height_mm"].get<double>(), d["press"]["target_height_mm"].get<double>(),
              d["press"]["tolerance_mm"].get<double>() + 0.1);
  // Scan: the fit follows the 0.2 mm-noise scans, and finds the dome's sphere.
  EXPECT_LT(d["scan"]["fit_rms_mm"].get<double>(), 0.3);
  EXPECT_NEAR(d["scan"]["sphere_radius_mm"].get<double>(), d["scan"]["true_radius_mm"].get<double>(),
              0.01 * d["scan"]["true_radius_mm"].get<double>());
  // Deflectometry: the polishing ripple the scan missed is measured where the
  // sculpture is seen, and the sculpture made for the measurement is right in
  // the polished mirror, ten times nearer than the one made for the scan.
  const nlohmann::json& deflect = d["deflect"];
  EXPECT_GE(deflect["coverage"].get<double>(), 0.1);  // the part of the mirror around where the sculpture is seen
  EXPECT_LE(deflect["sculpted_for_the_measurement"]["error_px_median"].get<double>(),
            0.1 * deflect["sculpted_for_the_scan"]["error_px_median"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "deflect" / "mirror.ply"));
  EXPECT_TRUE(fs::exists(dir / "demo" / "error_in_polished_mirror_scan.png"));
  // Sculpt against the measured mirror: every point seen lands on its pixel;
  // as first placed, the deformed sculpture is also seen directly (R).
  EXPECT_LT(d["sculpt"]["error_px_p95"].get<double>(), 1.0);
  EXPECT_GT(d["sculpt"]["artifacts"]["R"].get<int>(), 0);
  // Optimize never makes it worse; the optimised placement verifies.
  EXPECT_LE(d["optimize"]["E_after"].get<double>(), d["optimize"]["E_before"].get<double>());
  EXPECT_GT(d["optimize"]["agreement"].get<double>(), 0.95);
  EXPECT_LT(d["optimize"]["error_px_p95"].get<double>(), 1.0);
  // Fab: a valid closed casting, exported.
  EXPECT_TRUE(d["fab"]["closed"].get<bool>());
  EXPECT_TRUE(d["fab"]["manifold"].get<bool>());
  EXPECT_FALSE(d["fab"]["self_intersecting"].get<bool>());
  EXPECT_GT(d["fab"]["volume_mm3"].get<double>(), 0);
  EXPECT_TRUE(fs::exists(dir / "fab" / "casting.stl"));
  EXPECT_TRUE(fs::exists(dir / "fab" / "casting.3mf"));

  // Every step is current, so `status` says so.
  const auto status = apps::testing::RunAnamorph("status " + dir.string() + " --json");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  for (const auto& s : nlohmann::json::parse(status.out)) EXPECT_EQ(s["state"], "up to date") << s.dump();

  // The report opens with no console errors and shows every section and image.
  const auto browser = piece::testing::LoadInChromium(dir / d["report"].get<std::string>());
  ASSERT_EQ(browser.exit_code, 0);
  EXPECT_TRUE(browser.console.empty()) << browser.console;
  for (const char* id : {"status", "press", "scan", "deflect", "views", "installation", "zone", "optimize", "fab", "warnings"}) {
    EXPECT_NE(browser.dom.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_EQ(browser.dom.find("This step has not run yet."), std::string::npos);
  // No entity escaped twice (it would show as "&sup3;" on the page).
  EXPECT_FALSE(std::regex_search(browser.dom, std::regex("&amp;[a-z]+[0-9]*;"))) << "an HTML entity escaped twice";
  EXPECT_NE(browser.dom.find("volume (mm³)"), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(browser.dom, m, std::regex("data-images=\"(\\d+)/(\\d+)\"")));
  EXPECT_EQ(m[1], m[2]);
  EXPECT_GE(std::stoi(m[2]), 13);  // deflect's two maps and the demo's two error pictures among them
  EXPECT_NE(browser.dom.find("alt=\"demo/error_in_polished_mirror_measured.png\""), std::string::npos);
  // Press (pressure, height), optimiser and wall thickness: interactive charts in place of their three PNGs.
  EXPECT_NE(browser.dom.find("data-charts=\"4\""), std::string::npos);
}

}  // namespace
}  // namespace anamorph
