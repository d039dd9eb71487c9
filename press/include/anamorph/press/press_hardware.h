#pragma once
// The press as the controller sees it, in the shape of a ros2_control
// hardware interface: Read() returns the state of every sensor, Write()
// sends every command, and the hardware owns the clock the loop runs on.
// Two implementations: ModbusPressHardware (the real PLC over Modbus and the
// serial gauge, wall time) and SimulatedPress (the plant physics in process,
// simulated time). Neither throws once opened: errors are statuses.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "anamorph/press/gauge_reader.h"
#include "anamorph/press/io_status.h"

namespace anamorph::press {

struct PressState {
  double t_s = 0.0;  // hardware clock when the state was read
  IoStatus plc;      // the PLC read; the PLC fields below are valid only when ok
  double pressure_bar = 0.0;
  double pump_feedback_l_min = 0.0;
  bool has_volume = false;  // the PLC has a pump totaliser
  double volume_l = 0.0;
  double fault_word = 0.0;
  bool has_vent_feedback = false;
  bool vent_feedback = false;
  bool has_watchdog_echo = false;
  double watchdog_echo = 0.0;
  IoStatus gauge;                     // the gauge link (an error: unplugged)
  std::optional<GaugeSample> height;  // latest gauge sample (its own time and sequence)
  // Every sample since the last Read, oldest first, each with the time it was
  // taken (read at the port), not the time of this Read.
  std::vector<GaugeSample> height_samples;
};

struct PressCommand {
  double pump_l_min = 0.0;
  bool vent_open = true;
  bool inlet_open = false;
  bool write_vent = true;   // valves are written on change (or when refreshed)
  bool write_inlet = true;
  std::uint16_t watchdog = 0;  // changes every loop; the PLC vents when it stops changing
};

class PressHardware {
 public:
  virtual ~PressHardware() = default;
  // Connects; the clock starts at zero here.
  virtual IoStatus Open() = 0;
  virtual PressState Read() = 0;
  virtual IoStatus Write(const PressCommand& command) = 0;
  virtual void Close() = 0;
  // Seconds since Open on this hardware's clock.
  virtual double Now() const = 0;
  // Returns at time t_s (wall time: sleeps; simulated: advances the plant).
  virtual void WaitUntil(double t_s) = 0;
  // False for simulated time: work beside the loop (the refit) is then
  // waited for in place, so a run never depends on the machine's speed.
  virtual bool RealTime() const = 0;
  // The fault path: one attempt per transaction from now on.
  virtual void OnFault() = 0;
  virtual long transactions() const = 0;
  virtual long failures() const = 0;
  // Where the PLC and the gauge are (the run log header).
  virtual std::string Describe() const = 0;
};

}  // namespace anamorph::press
