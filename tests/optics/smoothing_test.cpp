// Quadric hit smoothing (paper §4) makes the deformation nearly independent
// of how the mirror is triangulated.
#include <gtest/gtest.h>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/deform.h"

namespace anamorph::optics {
namespace {

OpticalElement MeshMirror(const std::string& name, const mesh::TriMesh& m) {
  OpticalElement e;
  e.name = name;
  e.material = Material::kMirror;
  e.mesh = m;
  e.closed = true;
  return e;
}

double RmsDifference(const mesh::TriMesh& a, const mesh::TriMesh& b, const VertexPaths& pa, const VertexPaths& pb) {
  double sum = 0;
  int n = 0;
  for (int v = 0; v < a.NumVertices(); ++v) {
    if (pa.status[v] != VertexStatus::kMapped || pb.status[v] != VertexStatus::kMapped) continue;
    sum += (a.V.row(v) - b.V.row(v)).squaredNorm();
    ++n;
  }
  EXPECT_GT(n, a.NumVertices() / 2);
  return std::sqrt(sum / n);
}

TEST(Smoothing, TwoTriangulationsOfOneSphereAgreeFarBetterWithSmoothing) {
  const double R = 150;
  const OpticsScene ico({MeshMirror("ico", mesh::MakeIcosphere(4, R))});       // 5120 faces
  const OpticsScene uv({MeshMirror("uv", mesh::MakeUvSphere(40, 80, R))});     // 6320 faces
  const Eigen::Vector3d eye(0, -1000, 200);
  mesh::TorusKnotOptions k;
  k.radius = 25;
  k.tube_radius = 8;
  const mesh::TriMesh target = mesh::Transformed(mesh::MakeTorusKnot(k), Eigen::Affine3d(Eigen::Translation3d(60, 0, -40)));
  double rms[2];
  for (int smoothing = 0; smoothing < 2; ++smoothing) {
    TraceOptions trace;
    trace.smoothing = smoothing == 1;
    const VertexPaths pa = TraceVertexPaths(ico, eye, target, trace);
    const VertexPaths pb = TraceVertexPaths(uv, eye, target, trace);
    DeformOptions options;
    options.delta = 0.8;
    rms[smoothing] = RmsDifference(PlaceDeformedVertices(target, pa, options).mesh,
                                   PlaceDeformedVertices(target, pb, options).mesh, pa, pb);
  }
  RecordProperty("rms_without_mm", std::to_string(rms[0]));
  RecordProperty("rms_with_mm", std::to_string(rms[1]));
  std::printf("triangulation difference: %.4f mm without smoothing, %.4f mm with (ratio %.1f)\n", rms[0], rms[1],
              rms[0] / rms[1]);
  EXPECT_GT(rms[0] / rms[1], 10.0);
}

}  // namespace
}  // namespace anamorph::optics
