// Speed of the fab pipeline on a 1M-triangle deformed sculpture of about
// 400 mm (issue 6): validation, hollowing at 1 mm voxels, the whole pipeline
// without alpha wrap, and the alpha wrap on its own. Prints figures only.
// "Time" is wall-clock, "CPU" the CPU time of the whole process (all
// threads): on a shared machine the wall-clock time grows with the load, the
// CPU time much less.
//
//   build/bench/fab_bench --benchmark_filter='Validate|Hollow|Pipeline' --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "anamorph/fab/alpha_wrap.h"
#include "anamorph/fab/fab.h"
#include "anamorph/fab/hollow.h"
#include "anamorph/fab/validate_solid.h"
#include "sculptures.h"

namespace anamorph::fab {
namespace {

// 2500 x 200 x 2 = 1,000,000 triangles, about 400 mm across.
const mesh::TriMesh& Sculpture() {
  static const mesh::TriMesh m = testing::MakeSculpture({.size_mm = 400.0, .segments = 2500, .sides = 200});
  return m;
}

void BM_Validate(benchmark::State& state) {
  const mesh::TriMesh& m = Sculpture();
  for (auto _ : state) {
    const SolidCheck c = ValidateSolid(m);
    benchmark::DoNotOptimize(c.self_intersections);
    state.counters["valid"] = c.IsSolid();
  }
  state.counters["triangles"] = m.NumFaces();
}
BENCHMARK(BM_Validate)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();

void BM_Hollow1mm(benchmark::State& state) {
  const mesh::TriMesh& m = Sculpture();
  HollowOptions options;
  options.wall_mm = 4.0;
  options.voxel_mm = 1.0;
  for (auto _ : state) {
    const HollowResult h = Hollow(m, options);
    state.counters["cavity_triangles"] = h.cavity.NumFaces();
  }
}
BENCHMARK(BM_Hollow1mm)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();

void BM_PipelineWithoutAlphaWrap(benchmark::State& state) {
  const mesh::TriMesh& m = Sculpture();
  FabOptions options;  // defaults: 4 mm wall at 1 mm voxels, drain holes, +2 %
  options.repair_options.alpha_wrap = false;
  for (auto _ : state) {
    const FabResult r = Fabricate(m, options);
    state.counters["output_triangles"] = r.casting.NumFaces();
    state.counters["valid"] = r.output_check.IsSolid();
    for (const auto& [step, seconds] : r.seconds) state.counters["s_" + step] = seconds;
  }
}
BENCHMARK(BM_PipelineWithoutAlphaWrap)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();

// Alpha wrap at the default tolerance 0.3 mm (alpha 1.2 mm, offset 0.1 mm)
// and at a coarser 0.6 mm tolerance.
void BM_AlphaWrap(benchmark::State& state) {
  const mesh::TriMesh& m = Sculpture();
  const double tolerance = state.range(0) / 10.0;
  AlphaWrapOptions options;
  options.alpha_mm = 4.0 * tolerance;
  options.offset_mm = tolerance / 3.0;
  for (auto _ : state) {
    const mesh::TriMesh wrap = AlphaWrap(m, options);
    state.counters["wrap_triangles"] = wrap.NumFaces();
  }
  state.counters["alpha_mm"] = options.alpha_mm;
}
BENCHMARK(BM_AlphaWrap)->Arg(6)->Arg(3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
}  // namespace anamorph::fab

BENCHMARK_MAIN();
