#pragma once
// Simulator options that match a press configuration: its register map,
// unit id, die, sheet and material (true material = configured K x k_scale),
// so a controller configured by the file drives the simulator unchanged.
#include "anamorph/press/press_config.h"
#include "anamorph/press/simulator.h"

namespace anamorph::press {

SimulatorOptions SimulatorOptionsFor(const PressConfig& config, double k_scale = 1.0);
// The same on options set otherwise (the simulator's command-line flags).
void ApplyPressConfig(const PressConfig& config, double k_scale, SimulatorOptions* options);

}  // namespace anamorph::press
