// Three partial scans of 1M points each -> finished mirror mesh; prints the
// time of every step as counters (seconds).
#include <benchmark/benchmark.h>

#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/simulate.h"

namespace {

void BM_ScanPipeline(benchmark::State& state) {
  anamorph::scan::SimulateOptions so;
  so.points_per_scan = static_cast<int>(state.range(0));
  const anamorph::scan::SimulatedScans sim = anamorph::scan::SimulateScans(so);
  anamorph::scan::ScanResult r;
  for (auto _ : state) r = anamorph::scan::ProcessScans(sim.scans, {});
  for (const auto& [step, s] : r.seconds) state.counters[step + "_s"] = s;
  state.counters["points_in"] = static_cast<double>(r.points_in);
  state.counters["fit_rms_mm"] = r.fit.rms_mm;
}
BENCHMARK(BM_ScanPipeline)->Arg(1000000)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
