// Model against the truth of a simulated scene.
#include "anamorph/scan/scene_check.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {

SceneError CompareToScene(const SimulatedScans& sim, const ScanResult& r, double area_share, int samples) {
  if (!(area_share > 0 && area_share <= 1)) throw Error("CompareToScene: area_share must be in (0, 1]");
  if (samples < 1) throw Error("CompareToScene: samples must be >= 1");
  const double radius = std::sqrt(area_share) * sim.options.aperture_mm / 2;
  const Eigen::Isometry3d first_from_fixture = sim.scan_from_fixture[0];
  const Eigen::Isometry3d mirror_from_fixture = r.model.world_from_mirror.inverse() * first_from_fixture;
  const Eigen::Isometry3d fixture_from_mirror = mirror_from_fixture.inverse();
  const double golden = M_PI * (3 - std::sqrt(5.0));
  SceneError e;
  double sse = 0, sum = 0;
  int inside = 0;
  for (int k = 0; k < samples; ++k) {
    const double rho = radius * std::sqrt((k + 0.5) / samples), phi = k * golden;
    const double x = rho * std::cos(phi), y = rho * std::sin(phi);
    if (!sim.OnMirror(x, y)) continue;
    const Eigen::Vector3d q = mirror_from_fixture * Eigen::Vector3d(x, y, sim.MirrorHeight(x, y));
    if (!r.model.InAperture(q.x(), q.y())) continue;
    ++inside;
    const double dh = r.model.Height(q.x(), q.y()) - q.z();
    const Eigen::Vector3d n = fixture_from_mirror.linear() * r.model.Normal(q.x(), q.y());
    const double c = std::clamp(n.normalized().dot(sim.MirrorNormal(x, y)), -1.0, 1.0);
    const double angle = std::acos(c) * 180 / M_PI;
    sse += dh * dh, sum += angle;
    e.normal_max_deg = std::max(e.normal_max_deg, angle);
  }
  e.samples = inside;
  e.coverage = static_cast<double>(inside) / samples;
  if (inside) e.height_rms_mm = std::sqrt(sse / inside), e.normal_mean_deg = sum / inside;
  return e;
}

}  // namespace anamorph::scan
