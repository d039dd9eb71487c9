// The `anamorph press` command as a user runs it: `simulate` in its own
// process (ephemeral port, gauge pty), `run` against it, exit codes, SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

const std::string kProgram = std::string(ANAMORPH_BINARY_DIR) + "/anamorph";
const std::string kConfig = std::string(ANAMORPH_SOURCE_DIR) + "/examples/press/press.json";

std::string OutDir(const std::string& name) {
  const std::string dir = std::string(ANAMORPH_BINARY_DIR) + "/test_out/press_cli/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

pid_t Spawn(const std::vector<std::string>& args, int* stdout_fd) {
  int pipefd[2];
  if (stdout_fd && pipe(pipefd) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    if (stdout_fd) {
      dup2(pipefd[1], STDOUT_FILENO);
      close(pipefd[0]);
      close(pipefd[1]);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (stdout_fd) {
    close(pipefd[1]);
    *stdout_fd = pipefd[0];
  }
  return pid;
}

std::string ReadLine(int fd) {
  std::string line;
  char c;
  while (read(fd, &c, 1) == 1 && c != '\n') line += c;
  return line;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The stock configuration for a short run of one stroke (a 30 mm dome, its
// first stop at 80 %, done within 8 mm of the target: room for a loop held
// up on a busy machine; a purge and a
// deceleration as short as the simulator's 60 ms pump allows) and loose
// limits on the gauge's age and a Modbus reply: these tests are about the
// command, its exit statuses and signals, not about precision (the simulated
// press's tests) or deadlines on a busy machine.
std::string WireConfig(const std::string& dir) {
  std::ifstream in(kConfig);
  nlohmann::json j = nlohmann::json::parse(in);
  j["sheet"]["material"] = std::string(ANAMORPH_SOURCE_DIR) + "/examples/press/304.json";
  j["target_height_mm"] = 30;
  j["control"]["first_stop_fraction"] = 0.8;
  j["control"]["tolerance_mm"] = 8;
  j["control"]["decel_time_s"] = 0.4;
  j["identify"]["min_s"] = 0.5;
  j["identify"]["compliance_pressure_bar"] = 0.5;
  j["safety"]["gauge_max_age_ms"] = 2500;  // as the wire tests: a busy machine holds the simulator up
  j["modbus"]["timeout_ms"] = 500;
  const std::string path = dir + "/press.json";
  std::ofstream(path) << j.dump(2);
  return path;
}

// Waits until the run log in `dir` has a row in `state` (an event, not a
// duration); false if the process ended first or after a minute.
bool WaitForState(const std::string& dir, const std::string& state, pid_t pid) {
  for (int i = 0; i < 1200; ++i) {
    std::ifstream in(dir + "/run.csv");
    std::string line;
    while (std::getline(in, line))
      if (line.find("," + state + ",") != std::string::npos) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

struct Simulator {
  pid_t pid = -1;
  std::string modbus, gauge;
  Simulator() {
    int out = -1;
    pid = Spawn({kProgram, "press", "simulate", "--modbus", "tcp://127.0.0.1:0", "--gauge", "pty", "--watchdog-ms", "2000", "--quiet"},
                &out);
    modbus = ReadLine(out);
    gauge = ReadLine(out);
    close(out);
  }
  ~Simulator() {
    kill(pid, SIGTERM);
    Wait(pid);
  }
};

TEST(PressCli, SimulatePrintsEndpointsAndRunFormsAgainstIt) {
  Simulator sim;
  ASSERT_EQ(sim.modbus.rfind("modbus: tcp://127.0.0.1:", 0), 0u) << sim.modbus;
  ASSERT_EQ(sim.gauge.rfind("gauge: /dev/pts/", 0), 0u) << sim.gauge;
  const std::string url = sim.modbus.substr(8), dev = sim.gauge.substr(7);
  EXPECT_NE(url.substr(url.rfind(':') + 1), "0");  // a real port was picked
  const std::string out = OutDir("run");
  const std::string config = WireConfig(out);
  const pid_t run = Spawn({kProgram, "press", "run", config, "--out", out, "--modbus", url, "--gauge", dev,
                           "--target-height", "30", "--quiet"},
                          nullptr);
  EXPECT_EQ(Wait(run), 0);
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["exit_status"], 0);
  EXPECT_GT(j["final_height_mm"].get<double>(), 21.0);
  EXPECT_LE(j["final_height_mm"].get<double>(), 30.1);
  EXPECT_EQ(j["steps"], 0);
  EXPECT_TRUE(j["identification"]["pump_identified"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(out + "/run.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/run.csv"));
}

TEST(PressCli, BadInputExitsOneAndSigtermVentsWithExitThree) {
  Simulator sim;
  const std::string url = sim.modbus.substr(8), dev = sim.gauge.substr(7);
  const std::string bad = OutDir("bad");
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "run", kConfig, "--out", bad, "--modbus", "tcp://127.0.0.1", "--quiet"}, nullptr)), 1);
  EXPECT_FALSE(std::filesystem::exists(bad + "/run.csv"));
  const std::string out = OutDir("sigterm");
  const std::string config = WireConfig(OutDir("sigterm_config"));
  const pid_t run = Spawn({kProgram, "press", "run", config, "--out", out, "--modbus", url, "--gauge", dev, "--quiet"}, nullptr);
  // Once it is forming (the run log says so), stop it as a service manager would.
  ASSERT_TRUE(WaitForState(out, "form", run)) << "the run never started forming";
  kill(run, SIGTERM);
  EXPECT_EQ(Wait(run), 3);  // the vent feedback confirmed the vent
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["state"], "faulted");
  EXPECT_EQ(j["faults"][0]["code"], "STOPPED");
  EXPECT_TRUE(j["vent_confirmed"].get<bool>());
  EXPECT_GE(j["vent_confirmed_t_s"].get<double>(), j["vent_commanded_t_s"].get<double>());
  // Latched until --reset.
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "run", config, "--out", out, "--modbus", url, "--gauge", dev, "--quiet",
                        "--target-height", "20"}, nullptr)),
            1);
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "run", config, "--out", out, "--modbus", url, "--gauge", dev, "--quiet",
                        "--target-height", "25", "--reset"}, nullptr)),
            0);
}

TEST(PressCli, FrozenModbusExitsFourWithTheVentNotConfirmed) {
  // A simulated PLC that stops answering mid-run: the host cannot confirm the vent.
  int sim_out = -1;
  const pid_t sim = Spawn({kProgram, "press", "simulate", "--modbus", "tcp://127.0.0.1:0", "--gauge", "pty", "--watchdog-ms", "2000",
                           "--fault", "modbus_frozen@t=1.5", "--quiet"},
                          &sim_out);
  const std::string url = ReadLine(sim_out).substr(8), dev = ReadLine(sim_out).substr(7);
  close(sim_out);
  const std::string out = OutDir("frozen");
  const std::string config = WireConfig(OutDir("frozen_config"));
  int err = -1;
  int errpipe[2];
  ASSERT_EQ(pipe(errpipe), 0);
  const pid_t run = fork();
  if (run == 0) {
    dup2(errpipe[1], STDERR_FILENO);
    close(errpipe[0]);
    close(errpipe[1]);
    execl(kProgram.c_str(), kProgram.c_str(), "press", "run", config.c_str(), "--out", out.c_str(), "--modbus", url.c_str(), "--gauge",
          dev.c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(errpipe[1]);
  err = errpipe[0];
  std::string stderr_text;
  char buf[512];
  for (ssize_t n; (n = read(err, buf, sizeof(buf))) > 0;) stderr_text.append(buf, static_cast<size_t>(n));
  close(err);
  EXPECT_EQ(Wait(run), 4);
  kill(sim, SIGTERM);
  Wait(sim);
  EXPECT_NE(stderr_text.find("FAULT \xe2\x80\x94 VENT NOT CONFIRMED: MODBUS_TIMEOUT"), std::string::npos) << stderr_text;
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["exit_status"], 4);
  EXPECT_TRUE(j["vent_confirmed_t_s"].is_null());
  EXPECT_FALSE(j["vent_commanded_t_s"].is_null());
}

TEST(PressCli, DomeWritesTheMeshAndItsSummary) {
  const std::string out = OutDir("dome");
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "dome", kConfig, "--out", out + "/dome.ply", "--quiet"}, nullptr)), 0);
  EXPECT_TRUE(std::filesystem::exists(out + "/dome.ply"));
  std::ifstream in(out + "/dome.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["height_mm"].get<double>(), 120.0, 1e-9);
  EXPECT_GT(j["loaded_height_mm"].get<double>(), 121.0);
}

}  // namespace
