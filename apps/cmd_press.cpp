// `anamorph press`: run the hydroforming press, simulate it, calibrate the
// material from run logs, and predict the formed dome surface.
#include <csignal>
#include <atomic>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/press/calibrate.h"
#include "anamorph/press/controller.h"
#include "anamorph/press/dome_prediction.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/simulator.h"
#include "anamorph/press/simulator_for_config.h"
#include "anamorph/piece/press_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

press::PressConfig LoadConfigOrDefault(const std::string& path) {
  return path.empty() ? press::DefaultPressConfig() : press::LoadPressConfig(path);
}

struct RunArgs {
  std::string config, out, modbus, gauge;
  double target = -1.0;
  bool reset = false;
};

// Prints the outcome; the exit status is 0 done, 3 faulted with the vent
// confirmed, 4 faulted with the vent not confirmed (always said on stderr).
int Report(const press::RunSummary& s, const std::filesystem::path& summary, const CommonFlags& flags) {
  if (flags.json) std::cout << s.ToJson();
  else
    std::cout << "state: " << s.state << "\nfinal height: " << s.final_height_mm << " mm (target " << s.target_height_mm
              << " mm)\nsummary: " << summary.string() << "\n";
  if (!s.vent_not_confirmed.empty()) std::cerr << s.vent_not_confirmed << "\n";
  return s.ExitStatus();
}

int RunPieceCommand(const RunArgs& a, const CommonFlags& flags) {
  InstallSignalHandlers();
  const piece::PieceLayout p(a.config);
  piece::PressStepOptions o;
  o.modbus_url = a.modbus;
  o.gauge_device = a.gauge;
  o.target_height_mm = a.target;
  o.stop = &g_stop;
  o.reset = a.reset;
  o.quiet = flags.quiet;
  const press::RunSummary s = piece::RunPressStep(p, o, StepWarnings(flags));
  return Report(s, p.press() / "summary.json", flags);
}

int RunCommand(const RunArgs& a, const CommonFlags& flags) {
  if (piece::PieceLayout::IsPiece(a.config) && a.out.empty()) return RunPieceCommand(a, flags);
  if (a.out.empty()) throw Error("--out is required unless CONFIG is a piece folder");
  press::PressConfig c = press::LoadPressConfig(a.config);
  c.Override(a.modbus, a.gauge, a.target);
  c.Check();
  const std::filesystem::path out(a.out);
  InstallSignalHandlers();
  press::RunOptions o;
  o.out_dir = out;
  o.quiet = flags.quiet;
  o.stop = &g_stop;
  o.reset = a.reset;
  const press::RunSummary s = press::RunPress(c, o);
  return Report(s, out / "summary.json", flags);
}

struct SimArgs {
  std::string config, modbus = "tcp://127.0.0.1:0", gauge = "pty", rtu, faults_file;
  std::vector<std::string> faults;
  double material_scale = 1.0, duration = 0.0;
  press::SimulatorOptions sim;  // the flags that set a simulator option directly
};

int SimulateCommand(const SimArgs& a, const CommonFlags& flags) {
  const press::PressConfig c = LoadConfigOrDefault(a.config);
  press::SimulatorOptions o = a.sim;
  press::ApplyPressConfig(c, a.material_scale, &o);
  o.tcp_url = a.modbus == "none" ? "" : a.modbus;
  o.rtu_pty = !a.rtu.empty();
  if (o.rtu_pty && a.rtu != "pty") {
    const press::ModbusEndpoint e = press::ParseModbusUrl(a.rtu.rfind("rtu:", 0) == 0 ? a.rtu : "rtu:" + a.rtu);
    if (e.device != "pty") throw Error("--rtu: only \"pty\" (optionally rtu:pty?baud=N) is supported");
    o.rtu_baud = e.baud;
  }
  o.gauge_pty = a.gauge == "pty";
  if (!o.gauge_pty && a.gauge != "none") throw Error("--gauge: must be \"pty\" or \"none\"");
  for (const auto& f : a.faults) o.faults.push_back(press::ParseFaultSpec(f));
  if (!a.faults_file.empty()) {
    const auto more = press::ParseFaultFile(ReadFileBytes(a.faults_file, "--faults " + a.faults_file), a.faults_file);
    o.faults.insert(o.faults.end(), more.begin(), more.end());
  }
  press::PressSimulator sim(o);
  sim.Start();
  if (!sim.tcp_url().empty()) std::cout << "modbus: " << sim.tcp_url() << "\n";
  if (!sim.rtu_device().empty()) std::cout << "rtu: " << sim.rtu_device() << "\n";
  if (!sim.gauge_device().empty()) std::cout << "gauge: " << sim.gauge_device() << "\n";
  std::cout.flush();
  InstallSignalHandlers();
  const auto t0 = std::chrono::steady_clock::now();
  double last_print = -1e9;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (a.duration > 0.0 && t >= a.duration) break;
    if (!flags.quiet && t - last_print >= 1.0) {
      last_print = t;
      const auto s = sim.Snapshot();
      char b[200];
      std::snprintf(b, sizeof(b), "sim t=%.1f s p=%.3f bar h=%.3f mm pump=%.1f L/min vent=%d%s", s.physics.t_s, s.physics.pressure_bar,
                    s.physics.height_mm, s.physics.pump_flow_l_min, s.vent_open ? 1 : 0, s.watchdog_tripped ? " WATCHDOG" : "");
      std::cerr << b << "\n";
    }
  }
  const auto s = sim.Snapshot();
  sim.Stop();
  if (flags.json) {
    nlohmann::json j = {{"height_mm", s.physics.height_mm}, {"max_height_mm", s.physics.max_height_mm},
                        {"max_pressure_bar", s.max_pressure_bar}, {"vent_open", s.vent_open},
                        {"requests", s.requests}, {"faults_triggered", s.triggered}};
    std::cout << j.dump(2) << "\n";
  }
  return kOk;
}

struct CalArgs {
  std::vector<std::string> logs;
  std::string out, material;
};

int CalibrateCommand(const CalArgs& a, const CommonFlags& flags) {
  std::vector<std::filesystem::path> logs(a.logs.begin(), a.logs.end());
  std::optional<press::Material> prior;
  if (!a.material.empty()) prior = press::ResolveMaterial(a.material);
  const press::CalibrateSummary s = press::CalibrateFromLogs(logs, prior);
  const std::string summary = press::WriteCalibration(a.out, s);
  if (flags.json) std::cout << summary;
  else
    std::cout << "K = " << s.fit.material.k_mpa << " MPa, eps0 = " << s.fit.material.eps0 << ", n = " << s.fit.material.n
              << " (rms " << s.fit.rms_before_bar << " -> " << s.fit.rms_after_bar << " bar, " << s.fit.samples
              << " samples)\nmaterial: " << a.out << "\n";
  return kOk;
}

struct DomeArgs {
  std::string config, out;
  double height = -1.0, loaded = -1.0;
  int rings = 48, segments = 128;
};

int DomeCommand(const DomeArgs& a, const CommonFlags& flags) {
  press::DomePredictionOptions o;
  o.height_mm = a.height;
  o.loaded_height_mm = a.loaded;
  o.mesh.rings = a.rings;
  o.mesh.segments = a.segments;
  const press::DomePrediction d = press::PredictDome(LoadConfigOrDefault(a.config), o);
  const std::string summary = press::WriteDomePrediction(a.out, d);
  if (flags.json) std::cout << summary;
  else
    std::cout << "dome " << d.height_mm << " mm over " << d.die_diameter_mm << " mm (R = " << d.radius_of_curvature_mm
              << " mm, forming pressure " << d.forming_pressure_bar << " bar): " << a.out << "\n";
  return kOk;
}

const bool registered_press = RegisterCommand(
    "press", "Form a mirror dome on the hydroforming press (run, simulate, calibrate, dome)",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      cmd.require_subcommand(1);
      cmd.footer("Example: anamorph press simulate --modbus tcp://127.0.0.1:1502 --gauge pty &  anamorph press run my-piece --modbus tcp://127.0.0.1:1502 --gauge /dev/pts/N");
      static RunArgs run_args;
      auto* run = cmd.add_subcommand("run", "Form a dome to the target height (exit 3: safety stop, vented; 4: vent not confirmed)");
      AddCommonFlags(*run, flags);
      run->add_option("CONFIG", run_args.config, "Press configuration (JSON), or a piece folder")->required()->check(CLI::ExistingPath);
      run->add_option("--out", run_args.out, "Output folder: run.csv, summary.json, run.png (default for a piece: PIECE/press)");
      run->add_option("--target-height", run_args.target, "Target height after springback [mm] (overrides the file)");
      run->add_option("--modbus", run_args.modbus, "tcp://HOST:PORT or rtu:DEVICE?baud=115200 (overrides the file)");
      run->add_option("--gauge", run_args.gauge, "Gauge serial device, or \"modbus\" (overrides the file)");
      run->add_flag("--reset", run_args.reset, "Clear the latch of a faulted run in the same folder");
      run->callback([&] { exit_code = RunCommand(run_args, flags); });
      run->footer("Example: anamorph press run examples/press/press.json --out out/press --modbus tcp://127.0.0.1:1502 --gauge /dev/pts/3\n"
                  "         anamorph press run my-piece --modbus tcp://127.0.0.1:1502 --gauge /dev/pts/3");

      static SimArgs sim_args;
      auto* sim = cmd.add_subcommand("simulate", "Serve a simulated press (Modbus TCP/RTU and a gauge pty) until stopped");
      AddCommonFlags(*sim, flags);
      sim->add_option("CONFIG", sim_args.config, "Press configuration (register map, die, sheet); default map if omitted")
          ->check(CLI::ExistingFile);
      sim->add_option("--modbus", sim_args.modbus, "TCP endpoint to serve (port 0 picks a free port), or none")->capture_default_str();
      sim->add_option("--rtu", sim_args.rtu, "Also serve Modbus RTU on a pseudo-terminal: pty or rtu:pty?baud=N");
      sim->add_option("--gauge", sim_args.gauge, "pty or none")->capture_default_str();
      sim->add_option("--gauge-mode", sim_args.sim.gauge_mode, "stream or poll")->capture_default_str();
      sim->add_option("--gauge-rate", sim_args.sim.gauge_rate_hz, "Gauge lines per second")->capture_default_str();
      sim->add_option("--fault", sim_args.faults, "Fault to inject: KIND[@t=S|@h=MM] (repeatable)");
      sim->add_option("--faults", sim_args.faults_file, "File with one fault per line")->check(CLI::ExistingFile);
      sim->add_option("--material-scale", sim_args.material_scale, "True K / configured K")->capture_default_str();
      sim->add_option("--noise", sim_args.sim.gauge_noise_mm, "Gauge noise (standard deviation) [mm]")->capture_default_str();
      sim->add_option("--pressure-noise", sim_args.sim.pressure_noise_bar, "Pressure noise [bar]")->capture_default_str();
      sim->add_option("--trapped-air", sim_args.sim.physics.trapped_air_l, "Air under the sheet at the start [L]")->capture_default_str();
      sim->add_option("--pump-lag", sim_args.sim.physics.pump_time_constant_s, "Pump time constant [s]")->capture_default_str();
      sim->add_option("--dead-time", sim_args.sim.physics.pump_dead_time_s, "Pump dead time [s]")->capture_default_str();
      sim->add_option("--time-scale", sim_args.sim.time_scale, "Simulated seconds per second")->capture_default_str();
      sim->add_option("--watchdog-ms", sim_args.sim.watchdog_timeout_ms, "PLC watchdog timeout [ms]")->capture_default_str();
      sim->add_option("--slow-ms", sim_args.sim.slow_reply_ms, "Reply delay of the slow_replies fault [ms]")->capture_default_str();
      sim->add_option("--seed", sim_args.sim.seed, "Noise seed")->capture_default_str();
      sim->add_option("--duration", sim_args.duration, "Stop after this many seconds (0: until SIGINT/SIGTERM)");
      sim->callback([&] { exit_code = SimulateCommand(sim_args, flags); });
      sim->footer("Example: anamorph press simulate --modbus tcp://127.0.0.1:0 --gauge pty --fault burst@h=60");

      static CalArgs cal_args;
      auto* cal = cmd.add_subcommand("calibrate", "Fit K, eps0, n of the Swift law to run logs; write a material file");
      AddCommonFlags(*cal, flags);
      cal->add_option("LOGS", cal_args.logs, "run.csv files")->required()->check(CLI::ExistingFile);
      cal->add_option("--out", cal_args.out, "Material file to write (JSON)")->required();
      cal->add_option("--material", cal_args.material, "Prior material (304, 316 or a file); default: from the log header");
      cal->callback([&] { exit_code = CalibrateCommand(cal_args, flags); });
      cal->footer("Example: anamorph press calibrate out/press/run.csv --out examples/press/my_304.json");

      static DomeArgs dome_args;
      auto* dome = cmd.add_subcommand("dome", "Predicted formed dome surface as a mesh (PLY/OBJ/STL)");
      AddCommonFlags(*dome, flags);
      dome->add_option("CONFIG", dome_args.config, "Press configuration (die, sheet, material, target)")->check(CLI::ExistingFile);
      dome->add_option("--out", dome_args.out, "Mesh file")->required();
      dome->add_option("--height", dome_args.height, "Height after springback [mm] (default: the target)");
      dome->add_option("--loaded-height", dome_args.loaded, "Predict from a loaded (peak) height instead [mm]");
      dome->add_option("--rings", dome_args.rings, "Rings from pole to rim")->capture_default_str();
      dome->add_option("--segments", dome_args.segments, "Segments around the axis")->capture_default_str();
      dome->callback([&] { exit_code = DomeCommand(dome_args, flags); });
      dome->footer("Example: anamorph press dome examples/press/press.json --out out/dome.ply");
    });

}  // namespace
}  // namespace anamorph::apps
