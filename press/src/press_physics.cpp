#include "anamorph/press/press_physics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

namespace {
constexpr double kAtmBar = 1.01325;
}  // namespace

void PhysicsOptions::Check() const {
  auto rule = [](bool ok, const char* field, double v, const char* r) {
    if (!ok) {
      std::ostringstream s;
      s << "simulator." << field << " = " << v << ": " << r;
      throw Error(s.str());
    }
  };
  rule(cavity_volume_l >= 0.0, "cavity_volume_l", cavity_volume_l, "must be >= 0");
  rule(trapped_air_l >= 0.0 && trapped_air_l < cavity_volume_l + 1e-9, "trapped_air_l", trapped_air_l, "must be in [0, cavity_volume_l]");
  rule(water_bulk_modulus_mpa > 0.0, "water_bulk_modulus_mpa", water_bulk_modulus_mpa, "must be > 0");
  rule(pump_time_constant_s > 0.0, "pump_time_constant_s", pump_time_constant_s, "must be > 0");
  rule(pump_dead_time_s >= 0.0 && pump_dead_time_s <= 2.0, "pump_dead_time_s", pump_dead_time_s, "must be in [0, 2]");
  rule(pump_max_l_min > 0.0, "pump_max_l_min", pump_max_l_min, "must be > 0");
  rule(vent_cv_l_min > 0.0, "vent_cv_l_min", vent_cv_l_min, "must be > 0");
  material.Check();
  sheet.Check();
}

PressPhysics::PressPhysics(const PhysicsOptions& options) : options_(options), model_(options.material, options.sheet) {
  options_.Check();
  state_.air_l = options_.trapped_air_l;
}

// Cavity + cap volume minus what water and air occupy at the pressure the
// sheet carries at height h; increasing in h.
double PressPhysics::Mismatch(double h, double water_mm3) const {
  const double p_mpa = model_.PressureMpa(h, state_.plastic_strain);
  const double p_bar = 10.0 * p_mpa;
  const double cavity = options_.cavity_volume_l * kMm3PerL;
  const double water0 = cavity - options_.trapped_air_l * kMm3PerL;
  const double water = (water0 + water_mm3) * (1.0 - p_mpa / options_.water_bulk_modulus_mpa);
  const double air = state_.air_l * kMm3PerL * kAtmBar / (kAtmBar + p_bar);
  return cavity + CapVolume(options_.sheet.die_radius_mm, h) - water - air;
}

void PressPhysics::Solve() {
  const double w = state_.water_added_mm3;
  const double h_plastic = HeightFromStrain(options_.sheet.die_radius_mm, state_.plastic_strain);
  // Below the plastic height the sheet carries no pressure; the vent and leak
  // cannot drain it further (they are pressure driven).
  double lo = h_plastic;
  if (Mismatch(lo, w) >= 0.0) {
    state_.height_mm = h_plastic;
    state_.pressure_bar = 0.0;
    return;
  }
  double hi = std::max(state_.height_mm, lo) + 0.5;
  const double h_max = model_.InstabilityHeightMm() * 1.02;
  while (Mismatch(hi, w) < 0.0 && hi < h_max) hi = std::min(h_max, lo + 2.0 * (hi - lo) + 0.5);
  if (Mismatch(hi, w) < 0.0) {  // more water than the sheet can hold below the instability
    state_.burst = true;
    state_.height_mm = hi;
    state_.pressure_bar = 10.0 * model_.PressureMpa(hi, state_.plastic_strain);
    return;
  }
  for (int i = 0; i < 50 && hi - lo > 1e-7; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (Mismatch(mid, w) < 0.0) lo = mid; else hi = mid;
  }
  const double h = 0.5 * (lo + hi);
  state_.height_mm = h;
  state_.pressure_bar = 10.0 * model_.PressureMpa(h, state_.plastic_strain);
  // Plastic flow when the state lies on the loading curve.
  const double eps1 = PoleStrain(options_.sheet.die_radius_mm, h);
  state_.plastic_strain = std::max(state_.plastic_strain, model_.PlasticStrainAfterLoading(eps1));
  state_.max_height_mm = std::max(state_.max_height_mm, h);
}

// The command the pump acts on now: the one given pump_dead_time_s ago.
double PressPhysics::DelayedCommand(double command) {
  if (options_.pump_dead_time_s <= 0.0) return command;
  command_history_.emplace_back(state_.t_s, command);
  const double due = state_.t_s - options_.pump_dead_time_s;
  while (command_history_.size() > 1 && command_history_[1].first <= due + 1e-12) command_history_.pop_front();
  return command_history_.front().first <= due + 1e-12 ? command_history_.front().second : 0.0;
}

void PressPhysics::Step(double dt, const PhysicsInputs& in) {
  if (dt <= 0.0) return;
  state_.t_s += dt;
  const double delayed = DelayedCommand(in.pump_command_l_min);
  // Pump: first-order lag towards the clamped (delayed) command, unless stuck.
  if (!state_.pump_stuck) {
    const double cmd = std::clamp(delayed, 0.0, options_.pump_max_l_min);
    state_.pump_flow_l_min += (cmd - state_.pump_flow_l_min) * (1.0 - std::exp(-dt / options_.pump_time_constant_s));
  }
  const double delivered_l = in.inlet_open ? state_.pump_flow_l_min / 60.0 * dt : 0.0;
  state_.pumped_l += delivered_l;
  const double p = std::max(0.0, state_.pressure_bar);
  double out_l = 0.0;
  double air_out_l = 0.0;
  if (in.vent_open) {
    if (state_.air_l > 0.0) {
      // Water entering displaces the air pocket out of the vent at the top.
      air_out_l = std::min(state_.air_l, delivered_l + options_.vent_cv_l_min / 60.0 * std::sqrt(p) * dt);
    } else {
      out_l += options_.vent_cv_l_min / 60.0 * std::sqrt(p) * dt;
    }
  }
  if (state_.leaking)
    out_l += (options_.leak_l_min > 0.0 ? (p > 0.0 ? options_.leak_l_min : 0.0) : options_.leak_cv_l_min * std::sqrt(p)) / 60.0 * dt;
  if (state_.burst) out_l += options_.burst_cv_l_min / 60.0 * std::sqrt(p) * dt;
  // Outflow cannot take more than the water held above zero pressure.
  const double a = options_.sheet.die_radius_mm;
  const double h_plastic = HeightFromStrain(a, state_.plastic_strain);
  const double floor_mm3 = CapVolume(a, h_plastic) + (options_.trapped_air_l - state_.air_l + air_out_l) * kMm3PerL;
  state_.air_l -= air_out_l;
  double w = state_.water_added_mm3 + (delivered_l - out_l) * kMm3PerL;
  state_.water_added_mm3 = std::max(w, std::min(state_.water_added_mm3 + delivered_l * kMm3PerL, floor_mm3));
  Solve();
}

}  // namespace anamorph::press
