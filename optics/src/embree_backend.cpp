// The Embree implementation of the ray backend (ray_backend.h): the only file
// of the optics that includes Embree.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "anamorph/mesh/error.h"
#include "ray_backend.h"

namespace anamorph::optics::backend {
namespace {

// One process-wide device; Embree builds use TBB's threads.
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

float Far(double t_max) {
  return t_max >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity() : static_cast<float>(t_max);
}

// Debian's Embree has ray masks compiled in: a zero mask misses everything,
// so every field is set here.
RTCRayHit MakeRayHit(const RayQuery& q) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(q.ray.origin.x());
  rh.ray.org_y = static_cast<float>(q.ray.origin.y());
  rh.ray.org_z = static_cast<float>(q.ray.origin.z());
  rh.ray.dir_x = static_cast<float>(q.ray.direction.x());
  rh.ray.dir_y = static_cast<float>(q.ray.direction.y());
  rh.ray.dir_z = static_cast<float>(q.ray.direction.z());
  rh.ray.tnear = static_cast<float>(q.t_min);
  rh.ray.tfar = Far(q.t_max);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

constexpr int kPacket = 16;

// Lane `k` of a packet from query `q` (the same fields as MakeRayHit).
template <typename Packet>
void SetLane(Packet& p, int k, const RayQuery& q) {
  p.org_x[k] = static_cast<float>(q.ray.origin.x());
  p.org_y[k] = static_cast<float>(q.ray.origin.y());
  p.org_z[k] = static_cast<float>(q.ray.origin.z());
  p.dir_x[k] = static_cast<float>(q.ray.direction.x());
  p.dir_y[k] = static_cast<float>(q.ray.direction.y());
  p.dir_z[k] = static_cast<float>(q.ray.direction.z());
  p.tnear[k] = static_cast<float>(q.t_min);
  p.tfar[k] = Far(q.t_max);
  p.time[k] = 0;
  p.mask[k] = 0xFFFFFFFFu;
  p.id[k] = static_cast<unsigned>(k);
  p.flags[k] = 0;
}

RTCRay16& RaysOf(RTCRay16& p) { return p; }
RTCRay16& RaysOf(RTCRayHit16& p) { return p.ray; }

// Calls one(i) for a lone ray, and many(begin, count, valid, packet) for each
// run of 2..kPacket rays, `valid` marking the `count` live lanes. Every lane
// is filled (the dead ones repeat the last ray), so none holds garbage.
template <typename Packet, typename One, typename Many>
void ForEachPacket(std::span<const RayQuery> rays, One one, Many many) {
  const int n = static_cast<int>(rays.size());
  for (int begin = 0; begin < n; begin += kPacket) {
    const int count = std::min(kPacket, n - begin);
    if (count == 1) {
      one(begin);
      continue;
    }
    alignas(64) int valid[kPacket];
    alignas(64) Packet p;
    for (int k = 0; k < kPacket; ++k) {
      valid[k] = k < count ? -1 : 0;
      SetLane(RaysOf(p), k, rays[begin + std::min(k, count - 1)]);
    }
    many(begin, count, valid, p);
  }
}

}  // namespace

std::string DeviceConfig() {
  std::string config = "verbose=0";
  if (const char* extra = std::getenv(kDeviceConfigVariable); extra != nullptr && *extra != '\0') {
    config += ",";
    config += extra;
  }
  return config;
}

struct TriangleBvh::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

TriangleBvh::TriangleBvh(const BvhOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->scene = rtcNewScene(Device());
  // Low: Embree's Morton builder, several times faster to build, a little slower to trace.
  // (the geometries' quality too: it is what the builder of a one-mesh scene follows).
  rtcSetSceneBuildQuality(impl_->scene, options.fast_build ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM);
  if (options.robust) rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  fast_build_ = options.fast_build;
}

TriangleBvh::~TriangleBvh() = default;

int TriangleBvh::Add(const mesh::TriMesh& mesh) {
  RTCGeometry geometry = rtcNewGeometry(Device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  if (fast_build_) rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_LOW);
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
  const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  ++geometries_;
  return static_cast<int>(id);
}

void TriangleBvh::Commit() { rtcCommitScene(impl_->scene); }

TriangleHit TriangleBvh::Intersect(const RayQuery& q) const {
  TriangleHit hit;
  if (geometries_ == 0) return hit;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = MakeRayHit(q);
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.geometry = static_cast<int>(rh.hit.geomID);
  hit.face = static_cast<int>(rh.hit.primID);
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.t = rh.ray.tfar;
  return hit;
}

// Packets of 16 (one AVX-512 register per field; Embree splits them on
// narrower instruction sets). A lone ray goes through the single-ray call.
void TriangleBvh::Intersect(std::span<const RayQuery> rays, std::span<TriangleHit> hits) const {
  if (geometries_ == 0) return std::fill(hits.begin(), hits.end(), TriangleHit{});
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  const auto one = [&](int i) { hits[i] = Intersect(rays[i]); };
  ForEachPacket<RTCRayHit16>(rays, one, [&](int begin, int count, const int* valid, RTCRayHit16& p) {
    for (int k = 0; k < kPacket; ++k) p.hit.geomID[k] = p.hit.primID[k] = p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect16(valid, impl_->scene, &context, &p);
    for (int k = 0; k < count; ++k) {
      TriangleHit& h = hits[begin + k];
      h = TriangleHit{};
      if (p.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
      h.geometry = static_cast<int>(p.hit.geomID[k]);
      h.face = static_cast<int>(p.hit.primID[k]);
      h.u = p.hit.u[k];
      h.v = p.hit.v[k];
      h.t = p.ray.tfar[k];
    }
  });
}

// Embree marks an occluded ray with tfar = -inf.
void TriangleBvh::Occluded(std::span<const RayQuery> rays, std::span<std::uint8_t> occluded) const {
  if (geometries_ == 0) return std::fill(occluded.begin(), occluded.end(), std::uint8_t{0});
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  const auto one = [&](int i) {
    RTCRay r = MakeRayHit(rays[i]).ray;
    rtcOccluded1(impl_->scene, &context, &r);
    occluded[i] = r.tfar < 0;
  };
  ForEachPacket<RTCRay16>(rays, one, [&](int begin, int count, const int* valid, RTCRay16& p) {
    rtcOccluded16(valid, impl_->scene, &context, &p);
    for (int k = 0; k < count; ++k) occluded[begin + k] = p.tfar[k] < 0;
  });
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

}  // namespace anamorph::optics::backend
