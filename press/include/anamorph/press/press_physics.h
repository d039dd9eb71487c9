#pragma once
// The press as a physical system, for the simulator: pump with first-order
// dynamics, inlet and vent valves, compressible water in the die cavity, an
// optional trapped-air pocket (isothermal), leak and burst, and the sheet of
// the bulge model with its plastic state. Deterministic: noise is added by
// the simulator, not here.
#include <deque>
#include <utility>

#include "anamorph/press/bulge_model.h"

namespace anamorph::press {

struct PhysicsOptions {
  Material material = Stainless304();  // the true material
  Sheet sheet;
  double cavity_volume_l = 40.0;
  double trapped_air_l = 0.0;         // air under the sheet at the start (purged through the vent)
  double water_bulk_modulus_mpa = kWaterBulkModulusMpa;
  double pump_time_constant_s = 0.06;
  double pump_dead_time_s = 0.0;      // transport delay between the command and the pump's response
  double pump_max_l_min = 900.0;
  double vent_cv_l_min = 90.0;        // vent flow = cv sqrt(p / 1 bar)
  double leak_cv_l_min = 120.0;       // leak fault flow = cv sqrt(p / 1 bar) ...
  double leak_l_min = 0.0;            // ... or, when > 0, this flow whenever the cavity is under pressure
  double burst_cv_l_min = 6000.0;
  void Check() const;
};

struct PhysicsInputs {
  double pump_command_l_min = 0.0;
  bool vent_open = false;
  bool inlet_open = false;
};

struct PhysicsState {
  double t_s = 0.0;
  double height_mm = 0.0;
  double pressure_bar = 0.0;
  double pump_flow_l_min = 0.0;   // actual pump flow (the feedback)
  double pumped_l = 0.0;          // totaliser of delivered water
  double water_added_mm3 = 0.0;   // net water added since the flat start
  double air_l = 0.0;             // air at atmospheric pressure still trapped
  double plastic_strain = 0.0;    // in-plane plastic pole strain
  double max_height_mm = 0.0;
  bool burst = false;
  bool leaking = false;
  bool pump_stuck = false;
};

class PressPhysics {
 public:
  explicit PressPhysics(const PhysicsOptions& options);
  void Step(double dt_s, const PhysicsInputs& inputs);
  const PhysicsState& state() const { return state_; }
  const BulgeModel& model() const { return model_; }
  void StartLeak() { state_.leaking = true; }
  void Burst() { state_.burst = true; }
  void StickPump() { state_.pump_stuck = true; }

 private:
  double Mismatch(double h, double water_mm3) const;  // volume balance residual at height h
  void Solve();
  double DelayedCommand(double command);


  PhysicsOptions options_;
  BulgeModel model_;
  PhysicsState state_;
  std::deque<std::pair<double, double>> command_history_;  // (t, command) for the pump dead time
};

}  // namespace anamorph::press
