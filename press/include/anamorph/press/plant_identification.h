#pragma once
// Identification of the press plant from what the controller already does
// before forming: the pump's step response while purging through the open
// vent (first-order lag, dead time, steady gain and so its real maximum
// flow), and the cavity's compliance from the volume balance of the first
// stroke (water injected minus the dome's cap volume, against pressure).
#include <string>
#include <vector>

#include "anamorph/press/press_config.h"

namespace anamorph::press {

struct PumpSample {
  double t_s = 0.0;
  double command_l_min = 0.0;   // written at t_command_s, held until the next sample
  double feedback_l_min = 0.0;  // read at t_s
  double t_command_s = -1.0;    // when the command went out (< 0: at t_s)
  double command_time() const { return t_command_s >= 0.0 ? t_command_s : t_s; }
};

struct PumpModel {
  double time_constant_s = 0.1;
  double dead_time_s = 0.0;
  double gain = 1.0;             // steady feedback / command
  double max_flow_l_min = 0.0;   // gain x the command ceiling
  double rms_l_min = 0.0;        // fit residual
  bool identified = false;
};

// Least-squares fit of feedback = gain x first-order lag of the command
// delayed by the dead time. `problem` is empty when plausible under `o`,
// otherwise it says which figure is out of bounds and why it matters.
struct PumpIdentification {
  PumpModel model;
  std::string problem;
};
PumpIdentification IdentifyPump(const std::vector<PumpSample>& samples, double max_command_l_min, const IdentifyOptions& o);

// Expected pump feedback for a command sequence, one sample at a time.
class PumpPredictor {
 public:
  explicit PumpPredictor(const PumpModel& model) : model_(model) {}
  void SetModel(const PumpModel& model) { model_ = model; }
  // A command written at t_s (times never decrease).
  void Command(double t_s, double command_l_min);
  // The feedback expected at t_s from the commands written before.
  double ExpectedAt(double t_s);
  double expected() const { return expected_; }

 private:
  PumpModel model_;
  std::vector<std::pair<double, double>> commands_;  // recent (t, command)
  double expected_ = 0.0;
  double t_ = -1.0;
};

struct ComplianceSample {
  double pressure_bar = 0.0;
  double unaccounted_l = 0.0;  // water injected minus the cap volume of the dome
};
struct ComplianceFit {
  double compliance_l_per_bar = 0.0;
  double offset_l = 0.0;
  double rms_l = 0.0;
  int samples = 0;
  std::string problem;  // empty when plausible
};
// unaccounted = offset + compliance x pressure.
ComplianceFit FitCompliance(const std::vector<ComplianceSample>& samples, const IdentifyOptions& o);

}  // namespace anamorph::press
