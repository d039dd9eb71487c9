#pragma once
// Hydraulic bulge of a circular sheet clamped over a die of radius a.
//
// Geometry: spherical cap of height h, radius R = (a^2 + h^2) / (2h), volume
// V = pi h (3a^2 + h^2) / 6. Pole strain and thickness follow Hill (1950):
// in-plane (balanced biaxial) strain eps1 = ln(1 + h^2/a^2), thickness
// t = t0 / (1 + h^2/a^2)^2. Membrane equilibrium at the pole gives the stress
// sigma = p R / (2 t). The material is linear elastic (biaxial modulus
// E / (1 - nu)) up to the Swift flow stress K (eps0 + eps_p)^n, with effective
// plastic strain eps_p = 2 eps1_plastic; unloading is elastic, so the dome
// springs back to the height of its plastic strain. Units: mm, MPa
// (1 MPa = 10 bar), mm^3.
#include "anamorph/press/material.h"

namespace anamorph::press {

// Bulk modulus of water at room temperature (MPa): the one figure the
// simulator's physics and the controller's prior compliance share.
inline constexpr double kWaterBulkModulusMpa = 2200.0;

// Cubic millimetres in a litre: volumes are mm^3 here, flows L/min on the press.
inline constexpr double kMm3PerL = 1e6;

// Geometry of a spherical cap over a circle of radius a (one job each).
double DomeRadius(double a_mm, double h_mm);         // R; infinite at h = 0
double CapVolume(double a_mm, double h_mm);          // mm^3
double HeightFromVolume(double a_mm, double v_mm3);  // inverse of CapVolume
double PoleStrain(double a_mm, double h_mm);         // eps1 = ln(1 + h^2/a^2)
double HeightFromStrain(double a_mm, double eps1);   // inverse of PoleStrain

struct Sheet {
  double die_radius_mm = 500.0;
  double thickness_mm = 1.0;
  void Check() const;
};

class BulgeModel {
 public:
  BulgeModel(const Material& material, const Sheet& sheet);

  const Material& material() const { return material_; }
  const Sheet& sheet() const { return sheet_; }
  double BiaxialModulusMpa() const;

  double PoleThicknessMm(double h_mm) const;  // Hill 1950
  // Membrane stress on monotonic loading to pole strain eps1 (elastic, then Swift).
  double LoadingStressMpa(double eps1) const;
  // Stress at strain eps1 for a sheet that already carries in-plane plastic
  // strain eps1_plastic (elastic reloading until the loading curve).
  double StressMpa(double eps1, double eps1_plastic) const;
  // Plastic in-plane strain left after loading to eps1.
  double PlasticStrainAfterLoading(double eps1) const;

  // Pressure at height h on first loading, and for a pre-strained sheet.
  double LoadingPressureMpa(double h_mm) const;
  double PressureMpa(double h_mm, double eps1_plastic) const;
  // Height at pressure p for a pre-strained sheet (elastic line), and on the
  // loading branch below the instability point.
  double HeightAtPressure(double p_mpa, double eps1_plastic) const;
  double LoadingHeightAtPressure(double p_mpa) const;

  // Height after unloading (p = 0) from a peak loaded height, and its inverse.
  double UnloadedHeight(double loaded_h_mm) const;
  double SpringbackMm(double loaded_h_mm) const { return loaded_h_mm - UnloadedHeight(loaded_h_mm); }
  double LoadedHeightForUnloaded(double unloaded_h_mm) const;

  // Instability (maximum pressure) point of the loading curve (computed on
  // first use).
  double InstabilityHeightMm() const;
  double InstabilityPressureMpa() const;

 private:
  void FindInstability() const;

  Material material_;
  Sheet sheet_;
  mutable bool instability_known_ = false;
  mutable double instability_h_ = 0.0;
  mutable double instability_p_ = 0.0;
};

}  // namespace anamorph::press
