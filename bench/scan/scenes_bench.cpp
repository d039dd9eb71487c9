// Seeded random scenes (RandomScene) and the unseen scene of issue 12 through
// the whole pipeline: success rate within the figures (height RMS <= 0.03 mm,
// mean normal error <= 0.05 deg over 95 % of the aperture), refusals, the
// error distribution and the time per scene.
//
//   scenes_bench [--first-seed 1000] [--count 50] [--density 1] [--threads 0] [--unseen] [--decisions]
//
// --decisions prints the segmentation's decisions of every finished scene.
//
// The default scenes use seeds 7 (SimulateOptions) and 12 (UnseenScene); the
// seeded set starts at 1000.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/scene_check.h"
#include "anamorph/scan/simulate.h"

namespace {

using namespace anamorph::scan;
using anamorph::Quantile;

struct Outcome {
  std::string name, status, detail;
  double height = 0, normal = 0, seconds = 0, rim_error = 0;
  long long points = 0;
};

bool print_decisions = false;

Outcome Run(const std::string& name, const SimulateOptions& so, int threads) {
  Outcome out;
  out.name = name;
  const SimulatedScans sim = SimulateScans(so);
  for (const auto& s : sim.scans) out.points += s.size();
  ScanOptions o;
  o.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const ScanResult r = ProcessScans(sim.scans, o);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SceneError e = CompareToScene(sim, r);
    out.height = e.height_rms_mm, out.normal = e.normal_mean_deg;
    out.rim_error = r.segmentation.rim_radius_mm - so.aperture_mm / 2;
    if (print_decisions) {
      std::printf("  %s: aperture %.1f mm, sag radius %.1f mm, flange %.1f mm, step %.1f mm, ring %.1f mm high, "
                  "%.1f mm outer, noise %.3f mm, ripple %.3f mm / %.0f mm, %s\n",
                  name.c_str(), so.aperture_mm, so.radius_mm, so.flange_mm, so.ring_step_mm, so.ring_height_mm,
                  so.ring_outer_mm, so.noise_mm, so.ripple_amplitude_mm, so.ripple_period_mm,
                  so.bench ? "bench" : "no bench");
      for (const auto& d : r.segmentation.decisions) std::printf("  %s: %s\n", name.c_str(), d.c_str());
    }
    const bool ok = e.coverage >= 0.999 && e.height_rms_mm <= 0.03 && e.normal_mean_deg <= 0.05;
    out.status = ok ? "ok" : "WRONG";
    char buf[160];
    std::snprintf(buf, sizeof buf, "coverage %.3f, order %d, slope error %.4f deg, rim %s", e.coverage,
                  r.fit.residual_order, r.fit.slope_error_mrad * 0.18 / M_PI, r.segmentation.rim_method.c_str());
    out.detail = buf;
    for (const auto& [step, sec] : r.seconds) {
      std::snprintf(buf, sizeof buf, ", %s %.1f s", step.c_str(), sec);
      out.detail += buf;
    }
  } catch (const anamorph::Error& e) {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.status = "refused";
    out.detail = e.what();
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned first = 1000;
  int count = 50, threads = 0;
  double density = 1.0;
  bool unseen = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "scenes_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--first-seed") first = static_cast<unsigned>(std::atoi(next()));
    else if (a == "--count") count = std::atoi(next());
    else if (a == "--density") density = std::atof(next());
    else if (a == "--threads") threads = std::atoi(next());
    else if (a == "--unseen") unseen = true;
    else if (a == "--decisions") print_decisions = true;
    else {
      std::fprintf(stderr, "scenes_bench: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  std::vector<Outcome> all;
  auto report = [&](const Outcome& r) {
    std::printf("%-22s %-8s %9lld pts  height %.4f mm  normal %.4f deg  rim %+.2f mm  %6.1f s  %s\n", r.name.c_str(),
                r.status.c_str(), r.points, r.height, r.normal, r.rim_error, r.seconds, r.detail.c_str());
    std::fflush(stdout);
  };
  if (unseen)
    for (const char* mode : {"separate", "aligned", "fused"}) {
      // 3 x 300k partial scans; the fused scan holds 600k points, as in the issue.
      const bool fused = std::string(mode) == "fused";
      const SimulateOptions so = UnseenScene(mode, static_cast<int>((fused ? 200000 : 300000) * density));
      report(Run(std::string("unseen ") + mode, so, threads));
    }
  for (int k = 0; k < count; ++k) {
    const unsigned seed = first + static_cast<unsigned>(k);
    const SimulateOptions so = RandomScene(seed, density);
    Outcome r = Run("seed " + std::to_string(seed) + " " + so.export_mode + " x" + std::to_string(so.scans), so, threads);
    report(r);
    all.push_back(r);
  }
  if (all.empty()) return 0;
  int ok = 0, refused = 0, wrong = 0;
  std::vector<double> h, n, t;
  for (const auto& r : all) {
    ok += r.status == "ok", refused += r.status == "refused", wrong += r.status == "WRONG";
    if (r.status != "refused") h.push_back(r.height), n.push_back(r.normal);
    t.push_back(r.seconds);
  }
  std::printf("\n%d scenes (seeds %u-%u, density %.2f): %d within the figures (%.1f %%), %d refused, %d wrong\n",
              static_cast<int>(all.size()), first, first + count - 1, density, ok, 100.0 * ok / all.size(), refused, wrong);
  std::printf("height rms mm: median %.4f, p90 %.4f, max %.4f\n", Quantile(h, 0.5), Quantile(h, 0.9), Quantile(h, 1));
  std::printf("normal mean deg: median %.4f, p90 %.4f, max %.4f\n", Quantile(n, 0.5), Quantile(n, 0.9), Quantile(n, 1));
  std::printf("seconds per scene: median %.1f, max %.1f\n", Quantile(t, 0.5), Quantile(t, 1));
  return wrong ? 1 : 0;
}
