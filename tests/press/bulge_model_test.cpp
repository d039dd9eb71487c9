#include "anamorph/press/bulge_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anamorph/mesh/error.h"

namespace anamorph::press {
namespace {

const Sheet kSheet{500.0, 1.0};

TEST(BulgeGeometry, CapFormulas) {
  EXPECT_NEAR(DomeRadius(500.0, 120.0), (250000.0 + 14400.0) / 240.0, 1e-9);
  EXPECT_NEAR(CapVolume(500.0, 120.0), std::numbers::pi * 120.0 * (750000.0 + 14400.0) / 6.0, 1e-6);
  // A hemisphere: V = 2/3 pi a^3.
  EXPECT_NEAR(CapVolume(10.0, 10.0), 2.0 / 3.0 * std::numbers::pi * 1000.0, 1e-9);
  EXPECT_NEAR(HeightFromVolume(500.0, CapVolume(500.0, 87.5)), 87.5, 1e-6);
  EXPECT_NEAR(HeightFromStrain(500.0, PoleStrain(500.0, 61.0)), 61.0, 1e-9);
}

TEST(BulgeModel, HillThicknessAndMembraneStress) {
  const BulgeModel m(Stainless304(), kSheet);
  // Hill: t = t0 / (1 + (h/a)^2)^2.
  EXPECT_NEAR(m.PoleThicknessMm(120.0), 1.0 / std::pow(1.0 + 0.0576, 2), 1e-12);
  // p = 2 t sigma / R on the loading curve.
  const double h = 100.0;
  const double sigma = m.LoadingStressMpa(PoleStrain(500.0, h));
  EXPECT_NEAR(m.LoadingPressureMpa(h), 2.0 * m.PoleThicknessMm(h) * sigma / DomeRadius(500.0, h), 1e-12);
}

TEST(BulgeModel, SwiftFlowStressAfterYield) {
  const Material mat = Stainless304();
  const BulgeModel m(mat, kSheet);
  const double eps1 = 0.05;
  const double s = m.LoadingStressMpa(eps1);
  const double eps_p = 2.0 * (eps1 - s / m.BiaxialModulusMpa());
  EXPECT_NEAR(s, mat.k_mpa * std::pow(mat.eps0 + eps_p, mat.n), 1e-6);
  // Elastic below yield.
  const double tiny = 1e-4;
  EXPECT_NEAR(m.LoadingStressMpa(tiny), m.BiaxialModulusMpa() * tiny, 1e-9);
}

TEST(BulgeModel, PressureAt120mmIsPlausibleAndBelowInstability) {
  const BulgeModel m(Stainless304(), kSheet);
  const double p_bar = 10.0 * m.LoadingPressureMpa(120.0);
  EXPECT_GT(p_bar, 6.0);
  EXPECT_LT(p_bar, 12.0);
  EXPECT_GT(m.InstabilityHeightMm(), 150.0);
  EXPECT_GT(m.InstabilityPressureMpa(), m.LoadingPressureMpa(120.0));
  // The loading curve falls after the maximum.
  EXPECT_LT(m.LoadingPressureMpa(m.InstabilityHeightMm() + 20.0), m.InstabilityPressureMpa());
  EXPECT_LT(m.LoadingPressureMpa(m.InstabilityHeightMm() - 20.0), m.InstabilityPressureMpa());
}

TEST(BulgeModel, SpringbackIsElasticRecovery) {
  const BulgeModel m(Stainless304(), kSheet);
  const double hl = 122.0;
  const double hu = m.UnloadedHeight(hl);
  EXPECT_LT(hu, hl);
  // Springback of a few mm for a 1 m dome: sigma / Eb of strain times dh/deps.
  const double sigma = m.LoadingStressMpa(PoleStrain(500.0, hl));
  const double dh_deps = 500.0 * std::exp(PoleStrain(500.0, hl)) / (2.0 * std::sqrt(std::expm1(PoleStrain(500.0, hl))));
  EXPECT_NEAR(hl - hu, sigma / m.BiaxialModulusMpa() * dh_deps, 0.05);
  EXPECT_NEAR(m.LoadedHeightForUnloaded(hu), hl, 1e-6);
  // Reloading is elastic up to the previous loaded height, then follows the curve.
  const double eps_p = m.PlasticStrainAfterLoading(PoleStrain(500.0, hl));
  EXPECT_NEAR(m.HeightAtPressure(0.0, eps_p), hu, 1e-9);
  EXPECT_NEAR(m.HeightAtPressure(m.LoadingPressureMpa(hl), eps_p), hl, 1e-5);
  EXPECT_NEAR(m.PressureMpa(hl + 5.0, eps_p), m.LoadingPressureMpa(hl + 5.0), 1e-12);
}

TEST(BulgeModel, StifferMaterialNeedsMorePressure) {
  Material strong = Stainless304();
  strong.k_mpa *= 1.15;
  const BulgeModel a(Stainless304(), kSheet), b(strong, kSheet);
  EXPECT_GT(b.LoadingPressureMpa(100.0), 1.1 * a.LoadingPressureMpa(100.0));
  EXPECT_GT(b.SpringbackMm(100.0), a.SpringbackMm(100.0));
}

TEST(BulgeModel, RejectsBadInput) {
  Material bad = Stainless304();
  bad.n = 1.5;
  EXPECT_THROW(BulgeModel(bad, kSheet), Error);
  EXPECT_THROW(BulgeModel(Stainless304(), Sheet{500.0, -1.0}), Error);
  try {
    bad.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("material.n = 1.5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anamorph::press
