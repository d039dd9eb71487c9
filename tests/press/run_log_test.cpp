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

TEST(RunLog, KilledControllerLeavesAParsableLogWithEveryQueuedRow) {
  const auto dir = testing::TestOutDir("killed");
  const auto csv = dir / "run.csv";
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Child: the controller on the simulated press; at 3 s of simulated time,
    // while forming, the loop stops in the middle of a run (as if the machine
    // hung) and tells the parent, which kills it with SIGKILL.
    close(ready[0]);
    PressConfig c = LoadPressConfig(testing::ExampleConfigPath());
    SimulatedPress press(SimulatedPressFor(c));
    RunOptions ro;
    ro.out_dir = dir;
    ro.quiet = true;
    ro.on_row = [&](const LogRow& row) {
      if (row.t_s > 2.99) {  // the loop at 3 s (times are sums of periods)
        const char byte = 1;
        if (write(ready[1], &byte, 1) != 1) _exit(3);
        for (;;) pause();
      }
    };
    RunPress(c, ro, press);
    _exit(0);
  }
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1) << "the child run ended before it reached 3 s";
  close(ready[0]);
  // The writer thread flushes the queued rows on its own (every 50 ms): wait
  // for the row of 3 s to be on disk, then kill -9.
  bool flushed = false;
  for (int i = 0; i < 600 && !flushed; ++i) {
    try {
      const RunLogData d = ReadRunLog(csv);
      flushed = !d.rows.empty() && d.rows.back().t_s > 2.99;
    } catch (const Error&) {
    }
    if (!flushed) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(flushed) << "the queued rows never reached the file";
  const RunLogData d = ReadRunLog(csv);  // parses
  // Every loop up to the hang is there: 50 Hz from t = 0 to 3 s.
  ASSERT_EQ(d.rows.size(), 151u);
  EXPECT_NEAR(d.rows.back().t_s, 3.0, 1e-4);  // as written: 4 decimals
  for (size_t i = 0; i < d.rows.size(); ++i) EXPECT_NEAR(d.rows[i].t_s, 0.02 * static_cast<double>(i), 1e-4);
  EXPECT_EQ(d.header.count("config"), 1u);
  EXPECT_EQ(d.header.count("material"), 1u);
  EXPECT_EQ(d.header.count("identified_pump_time_constant_s"), 1u);  // the purge was over by 3 s
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));  // a killed run has no summary
}

}  // namespace
}  // namespace anamorph::press
