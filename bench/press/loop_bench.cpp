// Press loop figures: the I/O cost of one control loop over Modbus TCP
// loopback and RTU at 115200 baud on a pty, the sustained rate and period
// jitter (p50/p99) of the 50 Hz controller over a whole forming run, and how
// much faster than real time a run on the simulated press goes.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "anamorph/press/controller.h"
#include "anamorph/press/gauge_reader.h"
#include "anamorph/press/modbus_client.h"
#include "anamorph/press/plc_io.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/simulated_press.h"
#include "anamorph/press/simulator.h"

namespace anamorph::press {
namespace {

PressConfig Config() { return LoadPressConfig(std::filesystem::path(ANAMORPH_SOURCE_DIR) / "examples/press/press.json"); }

SimulatorOptions SimFor(const PressConfig& c, bool rtu) {
  SimulatorOptions o;
  o.map = c.map;
  o.physics.material = c.material;
  o.physics.material.k_mpa *= 1.15;
  o.physics.sheet = c.sheet();
  o.physics.cavity_volume_l = c.cavity_volume_l;
  o.tcp_url = rtu ? "" : "tcp://127.0.0.1:0";
  o.rtu_pty = rtu;
  return o;
}

// One loop's I/O as the controller does it: read every input, write the pump
// command and watchdog, poll the gauge.
void BM_LoopIo(benchmark::State& state) {
  const bool rtu = state.range(0) == 1;
  PressConfig c = Config();
  PressSimulator sim(SimFor(c, rtu));
  sim.Start();
  c.modbus.url = rtu ? "rtu:" + sim.rtu_device() + "?baud=115200" : sim.tcp_url();
  c.modbus.timeout_ms = 200;
  ModbusClient client(c.modbus);
  client.Connect();
  PlcIo io(c.map, client);
  c.gauge.device = sim.gauge_device();
  GaugeReader gauge(c.gauge);
  gauge.Open();
  const std::vector<std::string> names = {"pressure", "pump_feedback", "volume", "fault_word", "watchdog_echo", "vent_valve_feedback"};
  std::map<std::string, double> v;
  int wd = 0;
  long errors = 0;
  for (auto _ : state) {
    if (!io.Read(names, v).ok()) ++errors;
    if (!io.Write({{"pump_command", 0.0}, {"watchdog", ++wd}}).ok()) ++errors;
    gauge.Poll(0.0);
  }
  state.counters["errors"] = static_cast<double>(errors);
  state.counters["transactions_per_loop"] = static_cast<double>(client.transactions()) / std::max<long>(1, state.iterations());
  gauge.Close();
  client.Close();
  sim.Stop();
  state.SetLabel(rtu ? "RTU 115200 baud on a pty" : "TCP loopback");
}
BENCHMARK(BM_LoopIo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// A whole 120 mm forming run at 50 Hz: achieved rate and period jitter.
void BM_ControllerRun(benchmark::State& state) {
  const bool rtu = state.range(0) == 1;
  const int priority = static_cast<int>(state.range(1));
  RunSummary s;
  for (auto _ : state) {
    PressConfig c = Config();
    c.control.realtime_priority = priority;
    SimulatorOptions so = SimFor(c, rtu);
    so.realtime_priority = priority > 0 ? priority - 1 : 0;
    PressSimulator sim(so);
    sim.Start();
    c.modbus.url = rtu ? "rtu:" + sim.rtu_device() + "?baud=115200" : sim.tcp_url();
    c.gauge.device = sim.gauge_device();
    RunOptions ro;
    ro.out_dir = std::filesystem::path(ANAMORPH_BINARY_DIR) / "bench" / (rtu ? "press_run_rtu" : "press_run_tcp");
    std::filesystem::remove_all(ro.out_dir);
    ro.quiet = true;
    ro.write_plot = false;
    s = RunPress(c, ro);
    sim.Stop();
  }
  state.counters["rate_hz"] = s.loop.rate_hz;
  state.counters["p50_ms"] = s.loop.p50_ms;
  state.counters["p99_ms"] = s.loop.p99_ms;
  state.counters["max_ms"] = s.loop.max_ms;
  state.counters["loops"] = static_cast<double>(s.loop.loops);
  state.counters["final_mm"] = s.final_height_mm;
  state.SetLabel(std::string(rtu ? "RTU 115200 baud on a pty" : "TCP loopback") +
                 (priority > 0 ? ", SCHED_FIFO " + std::to_string(priority) : ", normal scheduling") + ", state " + s.state);
}
// Args: {0 TCP | 1 RTU, SCHED_FIFO priority (0 = normal scheduling)}.
BENCHMARK(BM_ControllerRun)->Args({0, 0})->Args({1, 0})->Args({0, 50})->Args({1, 50})->Iterations(1)->Unit(benchmark::kSecond);

// A whole 120 mm forming run on the in-process simulated press: simulated
// seconds per wall-clock second (the controller tests' speed-up).
void BM_SimulatedRun(benchmark::State& state) {
  const double lag = state.range(0) / 1000.0;
  RunSummary s;
  for (auto _ : state) {
    const PressConfig c = Config();
    SimulatedPressOptions so = SimulatedPressFor(c, 1.15);
    so.physics.pump_time_constant_s = lag;
    SimulatedPress press(so);
    RunOptions ro;
    ro.out_dir = std::filesystem::path(ANAMORPH_BINARY_DIR) / "bench" / "press_run_simulated";
    std::filesystem::remove_all(ro.out_dir);
    ro.quiet = true;
    ro.write_plot = false;
    s = RunPress(c, ro, press);
  }
  state.counters["simulated_s"] = s.duration_s;
  state.counters["speedup"] = benchmark::Counter(s.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["final_mm"] = s.final_height_mm;
  state.SetLabel("pump lag " + std::to_string(lag) + " s, state " + s.state);
}
// Arg: the pump's time constant in ms.
BENCHMARK(BM_SimulatedRun)->Arg(60)->Arg(1000)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace anamorph::press

BENCHMARK_MAIN();
