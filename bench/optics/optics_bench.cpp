// Speed of the optical core on two cores: deformation of 10k..1M vertices
// against a 1M-triangle freeform mirror (with and without the BVH build),
// the same rays cast with bare rtcIntersect1 as the reference, and the
// verification render at 1024x1024, and one evaluation of the artifact
// energy E (what `anamorph optimize` repeats) for a 100k-vertex sculpture.
//   build/bench/optics_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/verification.h"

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

// The same rays with bare Embree: eye-to-vertex, then one reflected ray by
// the flat triangle normal; no refinement, smoothing or bookkeeping.
void BM_BareEmbree(benchmark::State& state) {
  const mesh::TriMesh& target = Sculpture(static_cast<int>(state.range(0)));
  const mesh::TriMesh& m = Mirror().mesh;
  RTCDevice device = rtcNewDevice("verbose=0");
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.NumVertices()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.NumFaces()));
  for (int i = 0; i < m.NumVertices() * 3; ++i) vb[i] = static_cast<float>(m.V.data()[i]);
  for (int i = 0; i < m.NumFaces() * 3; ++i) ib[i] = static_cast<unsigned>(m.F.data()[i]);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  std::atomic<long> rays{0};
  for (auto _ : state) {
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
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays.load()), benchmark::Counter::kIsRate);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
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
void BM_ArtifactEnergy512(benchmark::State& state) {
  Installation base = LoadInstallation(std::string(ANAMORPH_SOURCE_DIR) + "/examples/dome/installation.json");
  base.sculpture.torus_knot->segments = 2000;
  base.sculpture.torus_knot->sides = 50;
  base.viewer.width = base.viewer.height = 512;
  const ArtifactEnergy energy(base);
  benchmark::DoNotOptimize(energy.Evaluate(base).E);  // the base geometry is cached, as in a search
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

BENCHMARK(BM_DeformIncludingBvhBuild)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeformTraceOnly)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareEmbree)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VerificationRender1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ArtifactEnergy512)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace anamorph::optics

BENCHMARK_MAIN();
