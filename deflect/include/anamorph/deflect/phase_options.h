#pragma once
// Thresholds of the fringe decoding (see src/phase.h), shared by calibrate and decode.
namespace anamorph::deflect {

struct PhaseOptions {
  double min_modulation = 0.15;     // fringe amplitude / (white - black) below which a pixel is dropped
  double min_swing_dn = 20;         // white - black below which a pixel sees no screen
  double max_saturated = 0.01;      // fraction of screen-lit pixels at 255 in the white photo: more is an error
  double min_valid_fraction = 0.005; // of the image: fewer decoded pixels is a "no modulation" error
  double max_unwrap_residual = 0.2; // cycles: inconsistent period orders drop the pixel
  void Check() const;
};

}  // namespace anamorph::deflect
