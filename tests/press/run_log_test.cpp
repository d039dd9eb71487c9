#include "anamorph/press/run_log.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>
#include <thread>

#include "anamorph/mesh/error.h"
#include "sim_fixture.h"

namespace anamorph::press {
namespace {

double UtcSeconds(const std::string& iso) {
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                  &tm.tm_sec, &ms) != 7)
    return -1.0;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

TEST(RunLog, WritesHeaderAndRowsThatReadBack) {
  const auto dir = testing::TestOutDir("run_log_basic");
  {
    RunLog log;
    log.Open(dir / "run.csv", {{"die_diameter_mm", "1000"}, {"material", "{\"k_mpa\": 1}"}});
    for (int i = 0; i < 10; ++i) {
      LogRow r;
      r.t_s = 0.02 * i;
      r.utc = UtcNow();
      r.state = "form";
      r.pressure_bar = 0.5 * i;
      r.height_mm = 2.0 * i;
      r.fault = i == 9 ? "MAX_PRESSURE" : "";
      log.Append(r);
    }
  }
  const RunLogData d = ReadRunLog(dir / "run.csv");
  EXPECT_EQ(d.header.at("die_diameter_mm"), "1000");
  EXPECT_EQ(d.header.at("material"), "{\"k_mpa\": 1}");
  ASSERT_EQ(d.rows.size(), 10u);
  EXPECT_DOUBLE_EQ(d.rows[4].pressure_bar, 2.0);
  EXPECT_DOUBLE_EQ(d.rows[4].height_mm, 8.0);
  EXPECT_EQ(d.rows[9].fault, "MAX_PRESSURE");
  EXPECT_FALSE(d.torn_tail);
  EXPECT_GT(UtcSeconds(d.rows[0].utc), 1.6e9);
}

TEST(RunLog, TornLastLineIsSkippedOtherDamageIsAnError) {
  const auto dir = testing::TestOutDir("run_log_torn");
  {
    RunLog log;
    log.Open(dir / "run.csv", {});
    LogRow r;
    r.utc = UtcNow();
    r.state = "form";
    log.Append(r);
    log.Append(r);
  }
  {
    std::ofstream out(dir / "run.csv", std::ios::app);
    out << "0.0600,2026-01-01T00:00:00.000Z,form,1.2";  // cut by a power failure
  }
  const RunLogData d = ReadRunLog(dir / "run.csv");
  EXPECT_EQ(d.rows.size(), 2u);
  EXPECT_TRUE(d.torn_tail);
  {
    std::ofstream out(dir / "bad.csv");
    out << "# anamorph press run log v1\nt_s,utc\n1,2,3\n4,5,6\n";
  }
  EXPECT_THROW(ReadRunLog(dir / "bad.csv"), Error);
}

TEST(RunLog, KilledControllerLeavesAParsableLogMissingAtMostTheLastSecond) {
  const auto dir = testing::TestOutDir("killed");
  const auto csv = dir / "run.csv";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Child: simulator and controller in one process, killed mid-run.
    PressConfig c = LoadPressConfig(testing::ExampleConfigPath());
    // Loose limits: this test is about the log, not about faults of a busy machine.
    c.safety.gauge_max_age_ms = 1000.0;
    c.safety.max_pressure_rate_bar_s = 30.0;
    SimulatorOptions so = testing::SimOptionsFor(c);
    PressSimulator sim(so);
    sim.Start();
    c.modbus.url = sim.tcp_url();
    c.gauge.device = sim.gauge_device();
    RunOptions ro;
    ro.out_dir = dir;
    ro.quiet = true;
    RunPress(c, ro);
    _exit(0);
  }
  // Parent: wait until the run is forming, then kill -9.
  double last_t = 0.0;
  int status = 0;
  for (int i = 0; i < 600 && last_t < 3.0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (waitpid(pid, &status, WNOHANG) == pid) {
      std::ifstream summary(dir / "summary.json");
      std::stringstream ss;
      ss << summary.rdbuf();
      FAIL() << "the child run ended before it was killed: " << ss.str();
    }
    try {
      const RunLogData d = ReadRunLog(csv);
      if (!d.rows.empty()) last_t = d.rows.back().t_s;
    } catch (const Error&) {
    }
  }
  ASSERT_GE(last_t, 3.0) << "the child run never got going";
  const double kill_utc =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  const RunLogData d = ReadRunLog(csv);  // parses
  ASSERT_GT(d.rows.size(), 100u);
  EXPECT_EQ(d.header.count("config"), 1u);
  EXPECT_EQ(d.header.count("material"), 1u);
  const double last_row_utc = UtcSeconds(d.rows.back().utc);
  EXPECT_LE(kill_utc - last_row_utc, 1.0) << "more than the last second was lost";
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));  // a killed run has no summary
}

}  // namespace
}  // namespace anamorph::press
