#include "demo_deflect.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/verify_through_optics.h"
#include "anamorph/optics/view_images.h"
#include "anamorph/piece/deflect_step.h"
#include "anamorph/piece/predicted_dome.h"

namespace anamorph::piece::internal {
namespace {

// The optic the deflect step measures: the first one that names a measured mesh.
size_t MeasuredOptic(const optics::Installation& inst) {
  for (size_t i = 0; i < inst.optics.size(); ++i) {
    if (!inst.optics[i].measured_mesh.empty()) return i;
  }
  throw Error(inst.file.string() + ": no optic names a \"measured_mesh\"; the demo's piece should (anamorph new writes one)");
}

// The scanned height field z = h(x, y) plus the ripple and the dent, with the
// exact normals of the sum: n ~ n_scan / n_scan.z - grad(ripple - dent).
mesh::TriMesh Polished(const mesh::TriMesh& scan, const PolishOptions& o, const Eigen::Vector2d& dent_at) {
  mesh::TriMesh out = scan;
  const double a = o.ripple_angle_deg * std::numbers::pi / 180, k = 2 * std::numbers::pi / o.ripple_wavelength_mm;
  const Eigen::Vector2d wave(std::cos(a), std::sin(a));
  for (int i = 0; i < out.NumVertices(); ++i) {
    const Eigen::Vector2d p(out.V(i, 0), out.V(i, 1));
    const Eigen::Vector2d d = p - dent_at;
    const double dent = o.dent_depth_mm * std::exp(-d.squaredNorm() / (2 * o.dent_sigma_mm * o.dent_sigma_mm));
    out.V(i, 2) += o.ripple_amplitude_mm * std::sin(k * wave.dot(p)) - dent;
    const Eigen::Vector2d gradient =
        o.ripple_amplitude_mm * k * std::cos(k * wave.dot(p)) * wave + dent * d / (o.dent_sigma_mm * o.dent_sigma_mm);
    const Eigen::Vector3d n = scan.N.row(i).transpose() / scan.N(i, 2);
    out.N.row(i) = Eigen::Vector3d(n.x() - gradient.x(), n.y() - gradient.y(), 1).normalized().transpose();
  }
  return out;
}

// Where on the mirror (in its own frame) the eye sees the sculpture: the
// centre of those points and the radius holding 95 % of them.
struct SeenRegion {
  Eigen::Vector3d centre;
  double radius_mm = 0;
  int pixels = 0;
};

SeenRegion RegionSeen(const optics::SculptResult& r, size_t optic) {
  const optics::Camera camera(r.installation.viewer);
  const Eigen::Affine3d local_from_world = r.installation.optics[optic].placement.WorldFromLocal().inverse();
  std::vector<Eigen::Vector3d> points;
  for (int y = 0; y < r.physical.height; ++y) {
    for (int x = 0; x < r.physical.width; ++x) {
      const int i = r.physical.Index(x, y);
      if (r.physical.face[i] < 0 || !r.physical.via_optics[i]) continue;
      const auto hit = r.scene->Intersect(camera.PixelRay(x + 0.5, y + 0.5), {});
      if (hit && hit->element == static_cast<int>(optic)) points.push_back(local_from_world * hit->point);
    }
  }
  if (points.size() < 100) throw Error("demo: the sculpture is seen in too little of the mirror to measure it");
  SeenRegion region;
  region.pixels = static_cast<int>(points.size());
  region.centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) region.centre += p / static_cast<double>(points.size());
  std::vector<double> distance;
  for (const Eigen::Vector3d& p : points) distance.push_back((p - region.centre).head<2>().norm());
  region.radius_mm = Quantile(distance, 0.95);
  return region;
}

// A camera above the region, its view a tenth wider than the region, and
// a 4K projector on a 4 m screen above it, as near the mirror as its
// reflections need: a convex mirror fans the camera's rays out, to about
// four times the region's width plus twice its width per curvature radius
// of height, far more than any monitor.
deflect::SimulateOptions RigOver(const mesh::TriMesh& polished, const SeenRegion& region, unsigned seed) {
  deflect::SimulateOptions o;
  o.seed = seed;
  // Decoded with the true rig (the long-focus camera sees too little of the
  // board views for a calibration): the calibration photos at the least cost.
  o.charuco_views = 4;
  o.print_supersample = 2;
  o.screen.width_px = 3840;
  o.screen.height_px = 2160;
  o.screen.pitch_mm = 1.05;
  o.look_at_mm = region.centre;
  std::string why;
  for (double height_mm : {1250.0, 1000.0, 800.0, 650.0, 500.0}) {
    o.camera_position_mm = region.centre + Eigen::Vector3d(-0.15 * height_mm, 0, height_mm);
    o.screen_z_mm = region.centre.z() + height_mm + 30;
    o.camera.fx = o.camera.fy = 0.5 * o.camera.height * height_mm / (1.1 * std::max(region.radius_mm, 50.0));
    try {
      deflect::SimulatedRig(polished, o);
      return o;
    } catch (const Error& e) {
      why = e.what();  // the reflections overflow the screen from this far: nearer
    }
  }
  throw Error("demo: the sculpture is seen in a " + Str(2 * region.radius_mm) + " mm wide part of the mirror around (" +
              Str(region.centre.x()) + ", " + Str(region.centre.y()) + ") mm, and no rig height fits its reflections on the "
              "screen; nearest: " + why);
}

nlohmann::json Seen(const optics::VerificationStats& s) {
  return {{"agreement", s.agreement}, {"error_px_median", s.error_px_median}, {"error_px_p95", s.error_px_p95}};
}

}  // namespace

nlohmann::json MeasurePolishedMirror(const PieceLayout& piece, const PolishOptions& polish, const StepProgress& log) {
  const std::filesystem::path dir = piece.root() / "demo";
  std::filesystem::create_directories(dir);
  optics::SculptOptions quiet;
  quiet.quiet = true;
  optics::Installation inst = LoadPieceInstallation(piece);
  const size_t optic = MeasuredOptic(inst);
  const optics::SculptResult on_scan = optics::ComputeSculpt(inst, quiet);
  const SeenRegion region = RegionSeen(on_scan, optic);

  const mesh::TriMesh polished = Polished(mesh::LoadMesh(piece.scanned_mirror()), polish, region.centre.head<2>());
  const std::filesystem::path truth = dir / "polished_mirror.ply";
  mesh::SaveMesh(truth, polished);
  const deflect::SimulateOptions rig = RigOver(polished, region, polish.seed);
  if (log) log("the sculpture is seen in a " + Str(2 * region.radius_mm) + " mm wide part of the mirror; photographing it");
  deflect::Simulate(polished, piece.rig(), rig);
  const deflect::DecodeResult measured = RunDeflectStep(piece, {}, log);

  inst = LoadPieceInstallation(piece);
  const optics::SculptResult on_measured = optics::ComputeSculpt(inst, quiet);
  inst.optics[optic].mesh = truth;
  inst.optics[optic].measured = inst.optics[optic].predicted = false;
  optics::ViewBuffer view;
  const optics::VerificationStats scan_seen = optics::VerifyThroughOptics(on_scan, optics::BuildOpticalElements(inst), &view);
  optics::WriteErrorPng(dir / "error_in_polished_mirror_scan.png", scan_seen, on_scan.intended, view);
  const optics::VerificationStats measured_seen =
      optics::VerifyThroughOptics(on_measured, optics::BuildOpticalElements(inst), &view);
  optics::WriteErrorPng(dir / "error_in_polished_mirror_measured.png", measured_seen, on_measured.intended, view);
  if (log) {
    log("seen in the polished mirror: the sculpture made for the scan is off by " + Str(scan_seen.error_px_median) +
        " px (median), the one made for the measurement by " + Str(measured_seen.error_px_median) + " px");
  }
  return {{"polish", {{"ripple_amplitude_mm", polish.ripple_amplitude_mm}, {"ripple_wavelength_mm", polish.ripple_wavelength_mm},
                      {"dent_depth_mm", polish.dent_depth_mm}}},
          {"region_seen", {{"centre_mm", {region.centre.x(), region.centre.y(), region.centre.z()}}, {"radius_mm", region.radius_mm}}},
          {"rig_camera_height_mm", rig.camera_position_mm.z() - region.centre.z()},
          {"coverage", measured.coverage},
          {"slope_rms_urad", measured.slope_rms_urad},
          {"sculpted_for_the_scan", Seen(scan_seen)},
          {"sculpted_for_the_measurement", Seen(measured_seen)},
          {"files", {"demo/polished_mirror.ply", "demo/error_in_polished_mirror_scan.png",
                     "demo/error_in_polished_mirror_measured.png", "rig/", "deflect/"}}};
}

}  // namespace anamorph::piece::internal
