#include "anamorph/press/press_physics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace anamorph::press {
namespace {

PhysicsOptions Options() {
  PhysicsOptions o;
  o.sheet = Sheet{500.0, 1.0};
  o.cavity_volume_l = 40.0;
  return o;
}

TEST(PressPhysics, VolumeBalanceAndModelPressure) {
  PressPhysics p(Options());
  // Pump 20 L with the vent closed.
  for (int i = 0; i < 4000 && p.state().pumped_l < 20.0; ++i) p.Step(0.005, {300.0, false, true});
  const PhysicsState& s = p.state();
  const double cap_l = CapVolume(500.0, s.height_mm) / 1e6;
  const double compress_l = (40.0 + s.pumped_l) * (s.pressure_bar / 10.0) / 2200.0;  // water held, compressed
  EXPECT_NEAR(cap_l + compress_l, s.pumped_l, 1e-3);
  EXPECT_NEAR(s.pressure_bar, 10.0 * p.model().LoadingPressureMpa(s.height_mm), 1e-6);
}

TEST(PressPhysics, VentingLeavesThePlasticHeight) {
  PressPhysics p(Options());
  for (int i = 0; i < 20000 && p.state().height_mm < 100.0; ++i) p.Step(0.002, {600.0, false, true});
  const double loaded = p.state().height_mm;
  for (int i = 0; i < 3000; ++i) p.Step(0.002, {0.0, true, false});
  EXPECT_NEAR(p.state().pressure_bar, 0.0, 1e-6);
  EXPECT_NEAR(p.state().height_mm, p.model().UnloadedHeight(loaded), 0.02);
  EXPECT_GT(loaded - p.state().height_mm, 1.0);  // springback of a few mm
}

TEST(PressPhysics, TrappedAirIsPurgedThroughTheOpenVent) {
  PhysicsOptions o = Options();
  o.trapped_air_l = 2.0;
  PressPhysics p(o);
  for (int i = 0; i < 1000; ++i) p.Step(0.002, {120.0, true, true});  // 4 L through the open vent
  EXPECT_NEAR(p.state().air_l, 0.0, 1e-9);
  EXPECT_LT(p.state().pressure_bar, 0.1);
}

TEST(PressPhysics, LeakBurstAndStuckPump) {
  PressPhysics p(Options());
  for (int i = 0; i < 20000 && p.state().height_mm < 50.0; ++i) p.Step(0.002, {600.0, false, true});
  const double p_before = p.state().pressure_bar;
  p.StickPump();
  p.Step(0.002, {0.0, false, true});
  EXPECT_GT(p.state().pump_flow_l_min, 500.0);  // ignores the command
  p.Burst();
  for (int i = 0; i < 200; ++i) p.Step(0.002, {0.0, false, false});
  EXPECT_LT(p.state().pressure_bar, 0.2 * p_before);
}

}  // namespace
}  // namespace anamorph::press
