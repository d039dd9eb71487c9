#include "embree_util.h"

#include <cstdlib>
#include <cstring>
#include <string>
#include <mutex>

#include "anamorph/mesh/error.h"

namespace anamorph::optics::embree {

std::string DeviceConfig() {
  std::string config = "verbose=0";
  if (const char* extra = std::getenv(kDeviceConfigVariable); extra != nullptr && *extra != '\0') {
    config += ",";
    config += extra;
  }
  return config;
}

RTCDevice Device() {
  static RTCDevice device = [] {
    const std::string config = DeviceConfig();
    RTCDevice d = rtcNewDevice(config.c_str());
    if (d == nullptr || rtcGetDeviceError(d) != RTC_ERROR_NONE) {
      throw Error(std::string("Embree: cannot create a device with \"") + config + "\" (check " +
                  kDeviceConfigVariable + ", e.g. isa=sse4.2 or isa=avx2)");
    }
    return d;
  }();
  return device;
}

unsigned AttachTriangles(RTCScene scene, const mesh::TriMesh& mesh) {
  RTCGeometry geometry = rtcNewGeometry(Device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  // rtcSetNewGeometryBuffer allocates with the padding Embree's SIMD loads need.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.NumVertices()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.NumFaces()));
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    for (int k = 0; k < 3; ++k) vertices[3 * v + k] = static_cast<float>(mesh.V(v, k));
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(mesh.F(f, k));
  }
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  return id;
}

bool RefineTriangleHit(const mesh::TriMesh& mesh, int face, const Ray& ray, double& t, double& u, double& v) {
  const Eigen::Vector3d a = mesh.V.row(mesh.F(face, 0)), b = mesh.V.row(mesh.F(face, 1)), c = mesh.V.row(mesh.F(face, 2));
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = ray.direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const Eigen::Vector3d s = ray.origin - a;
  const Eigen::Vector3d q = s.cross(e1);
  u = s.dot(p) / det;
  v = ray.direction.dot(q) / det;
  t = e2.dot(q) / det;
  return std::isfinite(t);
}

}  // namespace anamorph::optics::embree
