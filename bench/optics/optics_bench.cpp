// Speed of the optical core on two cores: deformation of 10k..1M vertices
// against a 1M-triangle freeform mirror (with and without the BVH build),
// the same rays cast with bare Embree as the reference (one ray per call with
// rtcIntersect1, and packets of 16 with rtcIntersect16), and the
// verification render at 1024x1024, and one evaluation of the artifact
// energy E (what `anamorph optimize` repeats) for a 100k-vertex sculpture,
// and the viewing zone's grid against one verification render (issue 15).
// After the runs it prints the ratios of issue 17's table (medians when
// repeated), so a regression shows as a number:
//   build/bench/optics_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/verification.h"
#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {
namespace {

const Eigen::Vector3d kEye(0, 0, 1500);

// A 1 m square freeform mirror (saddle plus ripples), 2 * 707^2 = 999,698 triangles.
OpticalElement FreeformMirror() {
  const int n = 708;
  OpticalElement e;
  e.name = "freeform";
  e.material = Material::kMirror;
  mesh::TriMesh& m = e.mesh;
  m.V.resize(n * n, 3);
  m.N.resize(n * n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = 1000.0 * i / (n - 1) - 500, y = 1000.0 * j / (n - 1) - 500;
      const double z = 1.5e-4 * (x * x - y * y) + 5 * std::sin(x / 60) * std::cos(y / 80);
      const double zx = 3e-4 * x + 5 / 60.0 * std::cos(x / 60) * std::cos(y / 80);
      const double zy = -3e-4 * y - 5 / 80.0 * std::sin(x / 60) * std::sin(y / 80);
      m.V.row(i * n + j) << x, y, z;
      m.N.row(i * n + j) = Eigen::RowVector3d(-zx, -zy, 1).normalized();
    }
  }
  m.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = (i + 1) * n + j;
      m.F.row(f++) << a, b, b + 1;
      m.F.row(f++) << a, b + 1, a + 1;
    }
  }
  return e;
}

const OpticalElement& Mirror() {
  static const OpticalElement mirror = FreeformMirror();
  return mirror;
}

// A torus knot of about `vertices` vertices, 400 mm across, seen in the mirror.
const mesh::TriMesh& Sculpture(int vertices) {
  static std::map<int, mesh::TriMesh> cache;
  auto it = cache.find(vertices);
  if (it != cache.end()) return it->second;
  mesh::TorusKnotOptions k;
  k.radius = 130;
  k.tube_radius = 40;
  k.sides = std::max(8, static_cast<int>(std::sqrt(vertices / 15.0)));
  k.segments = vertices / k.sides;
  return cache.emplace(vertices, mesh::Transformed(mesh::MakeTorusKnot(k), Eigen::Affine3d(Eigen::Translation3d(0, 0, -300))))
      .first->second;
}

void BM_DeformIncludingBvhBuild(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const OpticalElement& mirror = Mirror();
  for (auto _ : state) {
    state.PauseTiming();  // the scene takes its elements by value: copying the input is not the work measured
    std::vector<OpticalElement> elements{mirror};
    state.ResumeTiming();
    const OpticsScene scene(std::move(elements));
    const VertexPaths paths = TraceVertexPaths(scene, kEye, target, {});
    benchmark::DoNotOptimize(PlaceDeformedVertices(target, paths, {}).mapped);
  }
  state.counters["vertices"] = target.NumVertices();
}

// The scene of the 1M-triangle mirror alone (copy to floats, BVH build): the
// part of BM_DeformIncludingBvhBuild that no tracing speed can remove.
void BM_OpticsSceneBuild(benchmark::State& state) {
  const OpticalElement& mirror = Mirror();
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<OpticalElement> elements{mirror};
    state.ResumeTiming();
    const OpticsScene scene(std::move(elements));
    benchmark::DoNotOptimize(scene.scale());
  }
}

// The BVH of a sculpture (what every evaluation of E builds for the deformed
// one): part of BM_ArtifactEnergy512 that no tracing speed can remove.
void BM_MeshSceneBuild(benchmark::State& state) {
  const mesh::TriMesh& sculpture = Sculpture(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const MeshScene scene(sculpture);
    benchmark::DoNotOptimize(&scene);
  }
  state.counters["faces"] = sculpture.NumFaces();
}

void BM_DeformTraceOnly(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const OpticsScene scene({Mirror()});
  int mapped = 0;
  for (auto _ : state) {
    const VertexPaths paths = TraceVertexPaths(scene, kEye, target, {});
    mapped = static_cast<int>(std::count(paths.status.begin(), paths.status.end(), VertexStatus::kMapped));
  }
  // Each mapped vertex costs two queries: to the mirror, then the escape test.
  state.counters["rays_per_s"] = benchmark::Counter(double(target.NumVertices() + mapped) * state.iterations(),
                                                    benchmark::Counter::kIsRate);
  state.counters["mapped"] = mapped;
}

// The scene of the bare references: the mirror alone, as plain as Embree
// takes it (high build quality, no robust mode), built once.
struct BareScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // `as_traced`: the BVH settings the tracer's scene uses (medium build
  // quality, robust mode), for the floor its trace cannot go below.
  explicit BareScene(bool as_traced) {
    const mesh::TriMesh& m = Mirror().mesh;
    device = rtcNewDevice("verbose=0");
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, as_traced ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH);
    if (as_traced) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.NumVertices()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.NumFaces()));
    for (int i = 0; i < m.NumVertices() * 3; ++i) vb[i] = static_cast<float>(m.V.data()[i]);
    for (int i = 0; i < m.NumFaces() * 3; ++i) ib[i] = static_cast<unsigned>(m.F.data()[i]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~BareScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

const BareScene& Bare(bool as_traced = false) {
  static const BareScene bare(false), traced(true);
  return as_traced ? traced : bare;
}

// The same rays with bare Embree: eye-to-vertex, then one reflected ray by
// the flat triangle normal; no refinement, smoothing or bookkeeping. One ray
// per rtcIntersect1 call.
// One pass of those rays; returns how many were cast.
long BareTrace1(const mesh::TriMesh& target, RTCScene scene) {
  std::atomic<long> rays{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, target.NumVertices(), 256), [&](const tbb::blocked_range<int>& r) {
    long local = 0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (int v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3f d = (target.V.row(v).transpose() - kEye).normalized().cast<float>();
      RTCRayHit rh;
      rh.ray.org_x = kEye.x(); rh.ray.org_y = kEye.y(); rh.ray.org_z = kEye.z();
      rh.ray.dir_x = d.x(); rh.ray.dir_y = d.y(); rh.ray.dir_z = d.z();
      rh.ray.tnear = 0; rh.ray.tfar = INFINITY; rh.ray.mask = 0xFFFFFFFFu; rh.ray.flags = 0; rh.ray.time = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID; rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      ++local;
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      const Eigen::Vector3f n = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
      const Eigen::Vector3f o = kEye.cast<float>() + rh.ray.tfar * d;
      const Eigen::Vector3f r2 = d - 2 * d.dot(n) * n;
      rh.ray.org_x = o.x(); rh.ray.org_y = o.y(); rh.ray.org_z = o.z();
      rh.ray.dir_x = r2.x(); rh.ray.dir_y = r2.y(); rh.ray.dir_z = r2.z();
      rh.ray.tnear = 1e-3f; rh.ray.tfar = INFINITY;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      ++local;
    }
    rays += local;
  });
  return rays.load();
}

void BM_BareEmbree(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const RTCScene scene = Bare().scene;
  long rays = 0;
  for (auto _ : state) rays += BareTrace1(target, scene);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

// The same rays and scene in packets of 16 (rtcIntersect16): 16 neighbouring
// vertices' eye rays, then the reflected rays of those that hit, packed again.
// One pass of those rays in packets of 16; returns how many were cast.
long BareTrace16(const mesh::TriMesh& target, RTCScene scene) {
  std::atomic<long> rays{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, target.NumVertices(), 256), [&](const tbb::blocked_range<int>& r) {
    long local = 0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (int begin = r.begin(); begin < r.end(); begin += 16) {
      const int count = std::min(16, r.end() - begin);
      alignas(64) int valid[16];
      alignas(64) RTCRayHit16 p;
      Eigen::Vector3f d[16];
      for (int k = 0; k < 16; ++k) {
        valid[k] = k < count ? -1 : 0;
        d[k] = (target.V.row(begin + std::min(k, count - 1)).transpose() - kEye).normalized().cast<float>();
        p.ray.org_x[k] = kEye.x(); p.ray.org_y[k] = kEye.y(); p.ray.org_z[k] = kEye.z();
        p.ray.dir_x[k] = d[k].x(); p.ray.dir_y[k] = d[k].y(); p.ray.dir_z[k] = d[k].z();
        p.ray.tnear[k] = 0; p.ray.tfar[k] = INFINITY; p.ray.mask[k] = 0xFFFFFFFFu; p.ray.flags[k] = 0;
        p.ray.time[k] = 0; p.ray.id[k] = k;
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID; p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &p);
      local += count;
      for (int k = 0; k < 16; ++k) {
        if (valid[k] == 0 || p.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
          valid[k] = 0;
          continue;
        }
        const Eigen::Vector3f n = Eigen::Vector3f(p.hit.Ng_x[k], p.hit.Ng_y[k], p.hit.Ng_z[k]).normalized();
        const Eigen::Vector3f o = kEye.cast<float>() + p.ray.tfar[k] * d[k];
        const Eigen::Vector3f r2 = d[k] - 2 * d[k].dot(n) * n;
        p.ray.org_x[k] = o.x(); p.ray.org_y[k] = o.y(); p.ray.org_z[k] = o.z();
        p.ray.dir_x[k] = r2.x(); p.ray.dir_y[k] = r2.y(); p.ray.dir_z[k] = r2.z();
        p.ray.tnear[k] = 1e-3f; p.ray.tfar[k] = INFINITY;
        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        ++local;
      }
      rtcIntersect16(valid, scene, &context, &p);
    }
    rays += local;
  });
  return rays.load();
}

// Arg 1: on a BVH built as the tracer builds its own (medium quality, robust).
void BM_BareEmbree16(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const RTCScene scene = Bare(state.range(1) == 1).scene;
  long rays = 0;
  for (auto _ : state) rays += BareTrace16(target, scene);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

// The base and one candidate of BM_ArtifactEnergy512 (defined below).
struct EnergyCase {
  Installation base;
  std::unique_ptr<ArtifactEnergy> energy;
  EnergyCase();
};

// The traced rays and both bare references in turn within each iteration,
// and with them the deformation including its BVH build and one evaluation
// of E, so a change in the machine's load (two cores shared) falls on all of
// them alike; the ratios are reported directly.
void BM_TracedVsBareInTurn(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const OpticsScene scene({Mirror()});
  const RTCScene bare = Bare().scene;
  EnergyCase energy;
  double traced_s = 0, bare1_s = 0, bare16_s = 0, deform_s = 0, energy_s = 0;
  long traced_rays = 0, bare1_rays = 0, bare16_rays = 0;
  int k = 0;
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const VertexPaths paths = TraceVertexPaths(scene, kEye, target, {});
    const auto t1 = Clock::now();
    bare1_rays += BareTrace1(target, bare);
    const auto t2 = Clock::now();
    bare16_rays += BareTrace16(target, bare);
    const auto t3 = Clock::now();
    state.PauseTiming();  // as in BM_DeformIncludingBvhBuild: copying the input is not the work measured
    std::vector<OpticalElement> elements{Mirror()};
    Installation candidate = energy.base;
    candidate.deformation.delta = *energy.base.deformation.delta * (1 + 0.01 * ++k);
    state.ResumeTiming();
    const auto t3b = Clock::now();
    {
      const OpticsScene fresh(std::move(elements));
      benchmark::DoNotOptimize(PlaceDeformedVertices(target, TraceVertexPaths(fresh, kEye, target, {}), {}).mapped);
    }
    const auto t4 = Clock::now();
    benchmark::DoNotOptimize(energy.energy->Evaluate(candidate).E);
    const auto t5 = Clock::now();
    traced_rays += target.NumVertices() + std::count(paths.status.begin(), paths.status.end(), VertexStatus::kMapped);
    traced_s += seconds(t0, t1);
    bare1_s += seconds(t1, t2);
    bare16_s += seconds(t2, t3);
    deform_s += seconds(t3b, t4);
    energy_s += seconds(t4, t5);
  }
  const double traced = traced_rays / traced_s;
  state.counters["traced_vs_bare1"] = traced / (bare1_rays / bare1_s);
  state.counters["traced_vs_bare16"] = traced / (bare16_rays / bare16_s);
  state.counters["deform_x_bare1"] = deform_s / bare1_s;
  state.counters["E_x_bare1"] = energy_s / bare1_s;
}

// Intended + physical view at 1024 x 1024 of a 100k-vertex deformed sculpture, then the comparison.
void BM_VerificationRender1024(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(100000);
  const OpticsScene scene({Mirror()});
  const DeformResult deformed = PlaceDeformedVertices(target, TraceVertexPaths(scene, kEye, target, {}), {});
  const MeshScene target_scene(target), deformed_scene(deformed.mesh);
  CameraSpec spec;
  spec.eye = kEye;
  spec.look_at = Eigen::Vector3d(0, 0, 0);
  spec.up = Eigen::Vector3d::UnitY();
  spec.fov_deg = 20;
  spec.width = spec.height = 1024;
  const Camera camera(spec);
  double agreement = 0;
  for (auto _ : state) {
    const ViewBuffer a = RenderIntended(target_scene, camera);
    const ViewBuffer b = RenderPhysical(scene, deformed_scene, camera, {});
    agreement = Verify(target, deformed.mesh.F, a, b, camera).agreement;
  }
  state.counters["agreement"] = agreement;
}

// One evaluation of E at 512 x 512 on the bundled dome (a 1000 mm concave
// mirror) with a 100k-vertex torus knot. Arg 0: a new delta (deform, physical
// render, classification: the optimiser's common case); arg 1: a viewer move
// (the vertex paths are traced and the intended view rendered again too).
EnergyCase::EnergyCase() {
  base = LoadInstallation(std::string(ANAMORPH_SOURCE_DIR) + "/examples/dome/installation.json");
  base.sculpture.torus_knot->segments = 2000;
  base.sculpture.torus_knot->sides = 50;
  base.viewer.width = base.viewer.height = 512;
  energy = std::make_unique<ArtifactEnergy>(base);
  benchmark::DoNotOptimize(energy->Evaluate(base).E);  // the base geometry is cached, as in a search
}

void BM_ArtifactEnergy512(benchmark::State& state) {
  const EnergyCase c;
  const Installation& base = c.base;
  const ArtifactEnergy& energy = *c.energy;
  const bool move_viewer = state.range(0) == 1;
  int k = 0;
  double E = 0;
  for (auto _ : state) {
    Installation candidate = base;
    ++k;
    candidate.deformation.delta = *base.deformation.delta * (1 + 0.01 * k);
    if (move_viewer) candidate.viewer.eye.x() += k, candidate.viewer.look_at.x() += k;
    E = energy.Evaluate(candidate).E;
  }
  state.counters["E"] = E;
  state.counters["vertices"] = 2000 * 50;
}

// The viewing zone of `sculpt` (issue 15) on a bundled example at 512^2
// (arg 0: sphere-mirror, 1: glass-spheres), each iteration in turn: one
// verification render (intended + physical + Verify) at 512^2, one at the
// zone's 128^2, and the whole 5 x 5 x 3 grid, on scenes built once.
void BM_ViewingZoneInTurn(benchmark::State& state) {
  const char* example = state.range(0) == 0 ? "sphere-mirror" : "glass-spheres";
  Installation inst = LoadInstallation(std::string(ANAMORPH_SOURCE_DIR) + "/examples/" + example + "/installation.json");
  inst.viewer.width = inst.viewer.height = 512;
  inst.viewing_zone.enabled = false;
  const SculptResult r = ComputeSculpt(inst, {.quiet = true});
  const MeshScene target_scene(r.target), deformed_scene(r.deformed.mesh);
  const Eigen::Vector2i zone_size = ViewingZoneOptions{}.RenderSize(512, 512);
  CameraSpec zone_viewer = inst.viewer;
  zone_viewer.width = zone_size.x();
  zone_viewer.height = zone_size.y();
  const auto verify = [&](const CameraSpec& spec) {
    const Camera camera(spec);
    const ViewBuffer a = RenderIntended(target_scene, camera);
    const ViewBuffer b = RenderPhysical(*r.scene, deformed_scene, camera, inst.trace);
    return Verify(r.target, r.deformed.mesh.F, a, b, camera).agreement;
  };
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  double full_s = 0, small_s = 0, grid_s = 0;
  int points = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(verify(inst.viewer));
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(verify(zone_viewer));
    const auto t2 = Clock::now();
    const ViewingZone zone = EvaluateViewingZone(*r.scene, target_scene, deformed_scene, r.target, r.deformed.mesh.F,
                                                 zone_viewer, inst.trace, inst.viewing_zone.grid, 0, false);
    const auto t3 = Clock::now();
    points = static_cast<int>(zone.points.size());
    full_s += seconds(t0, t1);
    small_s += seconds(t1, t2);
    grid_s += seconds(t2, t3);
  }
  state.counters["points"] = points;
  state.counters["verify512_ms"] = 1e3 * full_s / state.iterations();
  state.counters["grid_ms"] = 1e3 * grid_s / state.iterations();
  state.counters["point_x_verify128"] = grid_s / points / small_s;
  state.counters["grid_x_verify512"] = grid_s / full_s;
}

BENCHMARK(BM_DeformIncludingBvhBuild)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeformTraceOnly)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareEmbree)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareEmbree16)->Args({10000, 0})->Args({100000, 0})->Args({1000000, 0})->Args({1000000, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TracedVsBareInTurn)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpticsSceneBuild)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeshSceneBuild)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VerificationRender1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ArtifactEnergy512)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ViewingZoneInTurn)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The console output, and then issue 17's table as ratios of this run's
// figures: medians when repeated (the aggregate rows), else the single runs.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred || !(r.aggregate_name.empty() || r.aggregate_name == "median")) continue;
      if (r.aggregate_name.empty() && r.repetitions > 1) continue;
      Figure& f = figures_[r.run_name.str()];
      f.ms = r.GetAdjustedRealTime();
      const auto rate = r.counters.find("rays_per_s");
      if (rate != r.counters.end()) f.rays_per_s = rate->second.value;
      if (const auto c = r.counters.find("traced_vs_bare1"); c != r.counters.end()) f.vs_bare1 = c->second.value;
      if (const auto c = r.counters.find("traced_vs_bare16"); c != r.counters.end()) f.vs_bare16 = c->second.value;
      if (const auto c = r.counters.find("deform_x_bare1"); c != r.counters.end()) f.deform_x = c->second.value;
      if (const auto c = r.counters.find("E_x_bare1"); c != r.counters.end()) f.energy_x = c->second.value;
      for (const char* key : {"points", "verify512_ms", "grid_ms", "point_x_verify128", "grid_x_verify512"})
        if (const auto c = r.counters.find(key); c != r.counters.end()) f.zone[key] = c->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto get = [&](const std::string& name) -> const Figure* {
      const auto it = figures_.find(name);
      return it == figures_.end() ? nullptr : &it->second;
    };
    const Figure* traced = get("BM_DeformTraceOnly/1000000/real_time");
    const Figure* bare1 = get("BM_BareEmbree/1000000/real_time");
    const Figure* bare16 = get("BM_BareEmbree16/1000000/0/real_time");
    const Figure* bare16_as_traced = get("BM_BareEmbree16/1000000/1/real_time");
    const Figure* build = get("BM_OpticsSceneBuild/real_time");
    const Figure* sculpture_build = get("BM_MeshSceneBuild/100000/real_time");
    const Figure* deform = get("BM_DeformIncludingBvhBuild/1000000/real_time");
    const Figure* energy = get("BM_ArtifactEnergy512/0/real_time");
    std::printf("\nIssue 17 figures, 1M vertices against the 1M-triangle mirror (goal in brackets):\n");
    if (traced && bare1) {
      std::printf("  traced rays/s vs bare rtcIntersect1   %5.2f M/s vs %5.2f M/s = %.2f  (>= 1.0)\n", traced->rays_per_s / 1e6,
                  bare1->rays_per_s / 1e6, traced->rays_per_s / bare1->rays_per_s);
    }
    if (traced && bare16) {
      std::printf("  traced rays/s vs bare rtcIntersect16  %5.2f M/s vs %5.2f M/s = %.2f\n", traced->rays_per_s / 1e6,
                  bare16->rays_per_s / 1e6, traced->rays_per_s / bare16->rays_per_s);
    }
    if (const Figure* turn = get("BM_TracedVsBareInTurn/1000000/real_time")) {
      std::printf("  in turn within each iteration (load changes fall on all alike):\n"
                  "    traced rays/s vs bare rtcIntersect1 %.2f (>= 1.0), vs bare rtcIntersect16 %.2f\n"
                  "    deform incl. BVH build %.2f x the bare rtcIntersect1 trace (<= 2.5 x), one E evaluation %.2f x (<= 0.35 x)\n",
                  turn->vs_bare1, turn->vs_bare16, turn->deform_x, turn->energy_x);
    }
    if (traced && bare16_as_traced) {
      std::printf("  traced rays/s vs bare rtcIntersect16 on the tracer's BVH (medium, robust)  %5.2f M/s = %.2f\n",
                  bare16_as_traced->rays_per_s / 1e6, traced->rays_per_s / bare16_as_traced->rays_per_s);
    }
    if (build && bare1) {
      std::printf("  BVH build alone / bare trace          %5.0f ms / %4.0f ms = %.2f x\n", build->ms, bare1->ms,
                  build->ms / bare1->ms);
    }
    if (deform && bare1) {
      std::printf("  deform incl. BVH build / bare trace   %5.0f ms / %4.0f ms = %.2f x  (<= 2.5 x)\n", deform->ms, bare1->ms,
                  deform->ms / bare1->ms);
    }
    if (energy && bare1) {
      std::printf("  one E evaluation (100k, 512^2) / bare trace  %4.0f ms / %4.0f ms = %.2f x  (<= 0.35 x)\n", energy->ms,
                  bare1->ms, energy->ms / bare1->ms);
    }
    if (sculpture_build && bare1) {
      std::printf("  of which the sculpture's BVH build alone      %4.0f ms / %4.0f ms = %.2f x\n", sculpture_build->ms,
                  bare1->ms, sculpture_build->ms / bare1->ms);
    }
    for (const auto& [arg, name] : {std::pair{"0", "sphere-mirror"}, std::pair{"1", "glass-spheres"}}) {
      const Figure* zone = get(std::string("BM_ViewingZoneInTurn/") + arg + "/real_time");
      if (!zone) continue;
      auto z = zone->zone;
      std::printf("Issue 15 viewing zone, %s (%.0f eye positions at 128^2, in turn):\n"
                  "  one point / one 128^2 verification render %.2f x  (<= 2 x)\n"
                  "  whole grid %.0f ms / one 512^2 verification render %.1f ms = %.1f x\n",
                  name, z["points"], z["point_x_verify128"], z["grid_ms"], z["verify512_ms"], z["grid_x_verify512"]);
    }
  }

 private:
  struct Figure {
    double ms = 0;
    double rays_per_s = 0;
    double vs_bare1 = 0, vs_bare16 = 0, deform_x = 0, energy_x = 0;  // BM_TracedVsBareInTurn
    std::map<std::string, double> zone;  // BM_ViewingZoneInTurn
  };
  std::map<std::string, Figure> figures_;
};

}  // namespace
}  // namespace anamorph::optics

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  anamorph::optics::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
