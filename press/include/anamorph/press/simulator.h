#pragma once
// Press simulator: a real Modbus peer (libmodbus TCP server on loopback and/or
// RTU on a pseudo-terminal) serving a register map, and a gauge streaming (or
// answering) ASCII lines on a pseudo-terminal, driven by PressPhysics with
// sensor noise, a PLC watchdog and injectable faults.
#include <memory>
#include <string>
#include <vector>

#include "anamorph/press/press_config.h"
#include "anamorph/press/press_physics.h"

namespace anamorph::press {

// Fault kinds: gauge_stall, gauge_unplugged, server_gone, slow_replies,
// exception_replies, leak, burst, stuck_pump, broken_pressure_wire,
// watchdog_ignored, gauge_stuck (lines keep coming with one frozen
// value) and modbus_frozen (the PLC stays connected but stops answering). Trigger at a simulated time, at a true dome height, or
// immediately ("burst@h=60", "gauge_stall@t=2.5", "leak").
struct FaultSpec {
  std::string kind;
  double at_time_s = -1.0;
  double at_height_mm = -1.0;
};
const std::vector<std::string>& FaultKinds();
FaultSpec ParseFaultSpec(const std::string& text);
// One spec per line; '#' starts a comment.
std::vector<FaultSpec> ParseFaultFile(const std::string& text, const std::string& where);

struct SimulatorOptions {
  PhysicsOptions physics;
  RegisterMap map = DefaultRegisterMap();
  int unit_id = 1;
  std::string tcp_url = "tcp://127.0.0.1:0";  // empty: no TCP server; port 0 picks a free port
  bool rtu_pty = false;                       // also serve RTU on a pseudo-terminal
  int rtu_baud = 115200;
  bool emulate_baud = true;                   // delay RTU replies by their time on a real line
  bool gauge_pty = true;
  std::string gauge_mode = "stream";          // or "poll" (answers any line)
  double gauge_rate_hz = 100.0;
  std::string gauge_prefix = "H";             // lines look like "H+0120.123 mm"
  double gauge_noise_mm = 0.05;
  double pressure_noise_bar = 0.003;
  double time_scale = 1.0;                    // simulated seconds per wall second
  double physics_rate_hz = 500.0;
  double watchdog_timeout_ms = 300.0;         // the PLC vents when the host stops refreshing
  double transducer_span_bar = 25.0;          // 4-20 mA span (a broken wire reads -span/4)
  double slow_reply_ms = 400.0;
  unsigned seed = 1;
  int realtime_priority = 0;  // SCHED_FIFO priority of the simulator threads, 0 = normal
  std::vector<FaultSpec> faults;
  void Check() const;
};

struct SimulatorSnapshot {
  PhysicsState physics;
  bool vent_open = false;     // actual valve state (commanded or forced by the PLC)
  bool inlet_open = false;
  double pump_command_l_min = 0.0;
  bool watchdog_tripped = false;
  double max_pressure_bar = 0.0;
  long requests = 0;
  long physics_steps = 0;   // each advances the plant by time_scale / physics_rate_hz
  std::vector<std::string> triggered;  // faults that fired, in order
};

class PressSimulator {
 public:
  explicit PressSimulator(const SimulatorOptions& options);
  ~PressSimulator();
  PressSimulator(const PressSimulator&) = delete;
  PressSimulator& operator=(const PressSimulator&) = delete;

  // Opens the servers and ptys and starts the threads; throws anamorph::Error.
  void Start();
  void Stop();
  std::string tcp_url() const;      // tcp://127.0.0.1:PORT or empty
  std::string rtu_device() const;   // /dev/pts/N or empty
  std::string gauge_device() const; // /dev/pts/N or empty
  SimulatorSnapshot Snapshot() const;
  void Inject(const std::string& kind);  // fire a fault now

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anamorph::press
