// Interactive speed of the studio (issue 8: a parameter change of a
// 100k-vertex sculpture shows the updated 256^2 preview within 150 ms on two
// cores): one slider event as the server handles it (merge, evaluate, PNG,
// PLY meshes), the same through HTTP with the page's three requests, and a
// viewer move, which traces every vertex again.
//   build/bench/studio_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/optics/installation.h"
#include "anamorph/studio/editor_session.h"
#include "anamorph/studio/studio_server.h"
// Last: httplib.h pulls <resolv.h>, whose macro `_res` clashes with Eigen.
#include <httplib.h>

namespace anamorph::studio {
namespace {

namespace fs = std::filesystem;

// examples/occluded with a 2500 x 40 = 100,000-vertex torus knot, as a piece folder.
fs::path MakeBigPiece() {
  const fs::path dir = fs::temp_directory_path() / "anamorph_studio_bench" / "occluded100k";
  fs::create_directories(dir);
  optics::Installation inst =
      optics::LoadInstallation(fs::path(ANAMORPH_SOURCE_DIR) / "examples/occluded/installation.json");
  inst.sculpture.torus_knot->segments = 2500;
  inst.sculpture.torus_knot->sides = 40;
  WriteTextAtomically(dir / "installation.json", optics::InstallationToJson(inst, dir));
  return dir;
}

std::string DeltaBody(int i) { return nlohmann::json{{"delta", i % 2 ? 0.62 : 0.58}}.dump(); }

void BM_PreviewDeltaChange100k(benchmark::State& state) {
  EditorSession session(MakeBigPiece(), SessionOptions{256});
  session.Preview("{}");  // the first preview traces the vertices; slider moves reuse them
  int i = 0;
  double evaluate = 0, png = 0, meshes = 0, total = 0;
  for (auto _ : state) {
    const auto summary = nlohmann::json::parse(session.Preview(DeltaBody(++i)));
    evaluate += summary["timing_s"]["evaluate"].get<double>();
    png += summary["timing_s"]["png"].get<double>();
    meshes += summary["timing_s"]["meshes"].get<double>();
    total += summary["seconds"].get<double>();
  }
  // Where the time goes, in ms per change: evaluation (place, render, classify), PNG, the PLY meshes, all of it.
  const double n = static_cast<double>(state.iterations());
  state.counters["evaluate_ms"] = 1e3 * evaluate / n;
  state.counters["png_ms"] = 1e3 * png / n;
  state.counters["meshes_ms"] = 1e3 * meshes / n;
  state.counters["compute_ms"] = 1e3 * total / n;
}
BENCHMARK(BM_PreviewDeltaChange100k)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PreviewDeltaChangeOverHttp100k(benchmark::State& state) {
  StudioOptions o;
  o.port = 0;
  StudioServer server({MakeBigPiece()}, o);
  server.Start();
  httplib::Client c("127.0.0.1", server.port());
  c.set_read_timeout(60, 0);
  const std::string api = "/api/pieces/occluded100k";
  c.Post((api + "/preview").c_str(), "{}", "application/json");
  int i = 0;
  for (auto _ : state) {
    // What the page does per slider event: the summary, the image, the deformed mesh.
    auto r = c.Post((api + "/preview").c_str(), DeltaBody(++i), "application/json");
    auto png = c.Get((api + "/preview.png").c_str());
    auto mesh = c.Get((api + "/mesh/deformed").c_str());
    if (!r || r->status != 200 || !png || !mesh) state.SkipWithError("request failed");
    benchmark::DoNotOptimize(mesh->body.size());
  }
  server.Stop();
}
BENCHMARK(BM_PreviewDeltaChangeOverHttp100k)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PreviewViewerMove100k(benchmark::State& state) {
  EditorSession session(MakeBigPiece(), SessionOptions{256});
  session.Preview("{}");
  int i = 0;
  for (auto _ : state) {
    const double x = 20.0 * (++i % 50);  // a new eye each time: no cached paths
    benchmark::DoNotOptimize(session.Preview(nlohmann::json{{"viewer", {{"eye", {x, -2500, 150}}}}}.dump()));
  }
}
BENCHMARK(BM_PreviewViewerMove100k)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace anamorph::studio

BENCHMARK_MAIN();
