#include "anamorph/press/simulator_for_config.h"

namespace anamorph::press {

SimulatorOptions SimulatorOptionsFor(const PressConfig& c, double k_scale) {
  SimulatorOptions o;
  ApplyPressConfig(c, k_scale, &o);
  return o;
}

void ApplyPressConfig(const PressConfig& c, double k_scale, SimulatorOptions* options) {
  SimulatorOptions& o = *options;
  o.map = c.map;
  o.unit_id = c.modbus.unit_id;
  o.physics.material = c.material;
  o.physics.material.k_mpa *= k_scale;
  o.physics.sheet = c.sheet();
  o.physics.cavity_volume_l = c.cavity_volume_l;
  // The plant never waits for the host's CPU: its threads as urgent as the host's loop.
  o.realtime_priority = c.control.realtime_priority;
}

}  // namespace anamorph::press
