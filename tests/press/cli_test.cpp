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

struct Simulator {
  pid_t pid = -1;
  std::string modbus, gauge;
  Simulator() {
    int out = -1;
    pid = Spawn({kProgram, "press", "simulate", "--modbus", "tcp://127.0.0.1:0", "--gauge", "pty", "--quiet"}, &out);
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
  const pid_t run = Spawn({kProgram, "press", "run", kConfig, "--out", out, "--modbus", url, "--gauge", dev,
                           "--target-height", "30", "--quiet"},
                          nullptr);
  EXPECT_EQ(Wait(run), 0);
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["state"], "done");
  EXPECT_NEAR(j["final_height_mm"].get<double>(), 30.0, 0.5);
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
  const pid_t run = Spawn({kProgram, "press", "run", kConfig, "--out", out, "--modbus", url, "--gauge", dev, "--quiet"}, nullptr);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  kill(run, SIGTERM);
  EXPECT_EQ(Wait(run), 3);
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["state"], "faulted");
  EXPECT_EQ(j["faults"][0]["code"], "STOPPED");
  // Latched until --reset.
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "run", kConfig, "--out", out, "--modbus", url, "--gauge", dev, "--quiet",
                        "--target-height", "20"}, nullptr)),
            1);
  EXPECT_EQ(Wait(Spawn({kProgram, "press", "run", kConfig, "--out", out, "--modbus", url, "--gauge", dev, "--quiet",
                        "--target-height", "25", "--reset"}, nullptr)),
            0);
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
