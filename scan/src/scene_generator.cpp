// Scenes for the virtual scanner drawn at random from wide ranges, and the
// unseen scene of the issue that asked for them.
#include <algorithm>
#include <cmath>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/simulate.h"

namespace anamorph::scan {

SimulateOptions RandomScene(unsigned seed, double density) {
  if (!(density > 0 && density <= 1)) throw Error("RandomScene: density = " + std::to_string(density) + ": must be in (0, 1]");
  // Its own stream, so the scene of a seed never changes when the scanner's draws do.
  std::mt19937 rng(seed * 2654435761u + 97u);
  std::uniform_real_distribution<double> U(0, 1);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * U(rng); };
  auto count = [&](int lo, int hi) { return std::min(hi, lo + static_cast<int>(U(rng) * (hi - lo + 1))); };
  SimulateOptions o;
  o.seed = seed;
  o.shape = "dome";
  o.aperture_mm = in(250, 1000);
  const double ra = o.aperture_mm / 2, sag = in(0.05, 0.15) * o.aperture_mm;
  o.radius_mm = (ra * ra + sag * sag) / (2 * sag);
  o.ring_height_mm = in(15, 80);
  o.flange_mm = U(rng) < 0.5 ? 0.0 : in(2, 15);
  o.ring_step_mm = U(rng) < 0.5 ? 0.0 : in(2, 12);
  const double width = in(20, 80);
  o.bolt_diameter_mm = std::min(16.0, 0.45 * width);
  o.bolt_height_mm = in(6, 14);
  o.ring_outer_mm = o.aperture_mm + 2 * o.flange_mm + 2 * width;
  const int features = count(4, 12);
  o.blocks = width >= 50 ? count(0, features / 2) : 0;
  o.bolts = features - o.blocks;
  o.block_height_mm = in(4, 10);
  o.bench = U(rng) < 0.85;
  o.bench_size_mm = o.ring_outer_mm + in(80, 700);
  o.clutter = count(0, 3);
  o.fixture_in_every_view = U(rng) < 0.7;
  o.scans = count(2, 5);
  o.overlap = in(0.15, 0.40);
  o.points_per_scan = std::max(1000, static_cast<int>(density * in(100000, 1000000)));
  o.noise_mm = in(0.05, 0.3);
  o.noise_lateral_ratio = in(0.25, 0.6);
  o.outlier_fraction = in(0, 0.03);
  o.holes_per_scan = count(0, 8);
  o.hole_radius_mm = in(5, 20);
  o.ripple_amplitude_mm = in(0.02, 0.1);
  o.ripple_period_mm = in(80, 200);
  o.max_spin_deg = 180;
  o.max_rotation_deg = 30;
  o.max_translation_mm = 300;
  const double mode = U(rng);
  o.export_mode = mode < 0.5 ? "separate" : mode < 0.75 ? "aligned" : "fused";
  o.Check();
  return o;
}

SimulateOptions UnseenScene(const std::string& export_mode, int points_per_view, unsigned seed) {
  SimulateOptions o;
  o.seed = seed;
  o.shape = "dome";
  o.aperture_mm = 1000;
  o.radius_mm = (500.0 * 500.0 + 120.0 * 120.0) / (2 * 120.0);  // 120 mm high
  o.ripple_amplitude_mm = 0.10;
  o.ripple_period_mm = 150;
  o.noise_mm = 0.2;
  o.noise_lateral_ratio = 0.3;
  o.outlier_fraction = 0.02;
  o.holes_per_scan = 6;
  o.hole_radius_mm = 15;
  o.ring_height_mm = 40;
  o.flange_mm = 5;
  o.ring_outer_mm = 1000 + 2 * 60;
  o.bolts = 8;
  o.blocks = 0;
  o.bench_size_mm = 1500;
  o.clutter = 1;
  o.fixture_in_every_view = true;  // "each sector seeing the whole ring"
  o.scans = 3;
  o.overlap = 0.25;  // 160 deg sectors
  o.points_per_scan = points_per_view;
  o.max_rotation_deg = 20;
  o.max_translation_mm = 100;
  o.export_mode = export_mode;
  o.Check();
  return o;
}

}  // namespace anamorph::scan
