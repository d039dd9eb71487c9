#include <nlohmann/json.hpp>

#include "anamorph/optics/installation.h"
#include "json_util.h"
#include "torus_knot_json.h"

namespace anamorph::optics {
namespace {

using nlohmann::json;

json PlacementJson(const Placement& p) {
  return {{"translate", ToJson(p.translate)}, {"rotate_deg", ToJson(p.rotate_deg)}, {"scale", p.scale}};
}

// Paths relative to the folder the document is saved in, so the folder can move.
std::string PathFrom(const std::filesystem::path& file, const std::filesystem::path& folder) {
  const std::filesystem::path absolute = std::filesystem::absolute(file).lexically_normal();
  const std::filesystem::path relative = absolute.lexically_relative(std::filesystem::absolute(folder).lexically_normal());
  return relative.empty() ? absolute.string() : relative.string();
}

json ShapeJson(const ShapeSpec& s) {
  json j = {{"type", ToString(s.type)}};
  switch (s.type) {
    case ShapeType::kPlane:
      j["width"] = s.width;
      j["length"] = s.length;
      break;
    case ShapeType::kDisk:
    case ShapeType::kSphere: j["radius"] = s.radius; break;
    case ShapeType::kSphericalCap:
      j["radius"] = s.radius;
      j["aperture"] = s.aperture;
      break;
    case ShapeType::kParaboloid:
      j["focal_length"] = s.focal_length;
      j["aperture"] = s.aperture;
      break;
    case ShapeType::kCylinder:
    case ShapeType::kCone:
      j["radius"] = s.radius;
      j["height"] = s.height;
      j["capped"] = s.capped;
      break;
  }
  j["resolution"] = s.resolution;
  return j;
}

json ZoneGridJson(const ViewingZoneGrid& g, bool enabled) {
  return {{"enabled", enabled}, {"half_extent_mm", ToJson(g.half_extent_mm)},
          {"points", {g.points.x(), g.points.y(), g.points.z()}}};
}

json ViewingZoneJson(const ViewingZoneOptions& z) {
  json j = ZoneGridJson(z.grid, z.enabled);
  if (z.width > 0) j["width"] = z.width;
  if (z.height > 0) j["height"] = z.height;
  if (z.floor_z_mm) j["floor_z_mm"] = *z.floor_z_mm;
  return j;
}

json LimitsJson(const MoveLimits& m) { return {{"translate_mm", ToJson(m.translate_mm)}, {"rotate_deg", ToJson(m.rotate_deg)}}; }

json OptimizeJson(const OptimizeSpec& o) {
  json j;
  if (o.delta) j["delta"] = {o.delta->min, o.delta->max};
  j["mu"] = {o.mu.min, o.mu.max};
  j["viewer"] = {{"translate_mm", ToJson(o.viewer_translate_mm)}};
  j["sculpture"] = LimitsJson(o.sculpture);
  if (o.sculpture_depth_mm > 0) j["sculpture"]["depth_mm"] = o.sculpture_depth_mm;
  j["optics"] = LimitsJson(o.optics);
  if (o.workspace) j["workspace"] = {{"min", ToJson(o.workspace->min())}, {"max", ToJson(o.workspace->max())}};
  if (o.max_size_mm) j["max_size_mm"] = *o.max_size_mm;
  j["min_coverage"] = o.min_coverage;
  j["budget"] = o.budget;
  j["seed"] = o.seed;
  if (o.zone != OptimizeZone{}) j["zone"] = ZoneGridJson(o.zone.grid, o.zone.enabled);
  return j;
}

}  // namespace

std::string InstallationToJson(const Installation& inst, const std::filesystem::path& folder) {
  json root;
  root["viewer"] = {{"eye", ToJson(inst.viewer.eye)}, {"look_at", ToJson(inst.viewer.look_at)}, {"up", ToJson(inst.viewer.up)},
                    {"fov_deg", inst.viewer.fov_deg}};
  json sculpture;
  if (inst.sculpture.torus_knot) {
    sculpture["shape"] = *inst.sculpture.torus_knot;
    sculpture["shape"]["type"] = "torus_knot";
  } else {
    sculpture["mesh"] = PathFrom(inst.sculpture.mesh, folder);
  }
  sculpture["transform"] = PlacementJson(inst.sculpture.placement);
  root["sculpture"] = sculpture;
  json optics = json::array();
  for (const ElementSpec& e : inst.optics) {
    json o = {{"name", e.name}, {"material", ToString(e.material)}};
    if (e.material == Material::kDielectric) o["ior"] = e.ior;
    if (e.shape) {
      o["shape"] = ShapeJson(*e.shape);
      o["trace"] = e.analytic ? "analytic" : "mesh";
    } else {
      o["mesh"] = PathFrom(e.mesh, folder);
      if (!e.predicted_mesh.empty()) o["predicted_mesh"] = PathFrom(e.predicted_mesh, folder);
      if (!e.measured_mesh.empty()) o["measured_mesh"] = PathFrom(e.measured_mesh, folder);
    }
    o["transform"] = PlacementJson(e.placement);
    optics.push_back(o);
  }
  root["optics"] = optics;
  root["deformation"] = {{"delta", inst.deformation.delta ? json(*inst.deformation.delta) : json("auto")},
                         {"mu", inst.deformation.mu},
                         {"max_bounces", inst.trace.max_bounces},
                         {"smoothing", inst.trace.smoothing},
                         {"unmapped", inst.deformation.unmapped == UnmappedPolicy::kKeep ? "keep" : "drop"},
                         {"max_stretch", inst.deformation.max_stretch},
                         {"keep_in_shadow", inst.deformation.keep_in_shadow},
                         {"cap_torn", inst.deformation.cap_torn},
                         {"resolve_folds", inst.deformation.resolve_folds}};
  // With delta/mu the ipd and blend still matter (the studio shows the size
  // stereo placement implies, and may switch to it): kept unless defaults.
  const DeformOptions defaults;
  const bool stereo = inst.deformation.placement == VertexPlacement::kStereo;
  if (stereo || inst.deformation.ipd_mm != defaults.ipd_mm || inst.deformation.stereo_blend != defaults.stereo_blend) {
    root["deformation"]["placement"] = stereo ? "stereo" : "delta";
    root["deformation"]["ipd_mm"] = inst.deformation.ipd_mm;
    root["deformation"]["stereo_blend"] = inst.deformation.stereo_blend;
  }
  root["render"] = {{"width", inst.viewer.width}, {"height", inst.viewer.height}};
  const ArtifactOptions& a = inst.artifacts;
  root["artifacts"] = {{"w0_reflection", a.w_reflection}, {"w1_occlusion", a.w_occlusion}, {"w2_path", a.w_path}, {"w3_disparity", a.w_disparity},
                       {"tolerance_px", a.tolerance_px}, {"max_stretch", a.max_stretch}};
  // No key in, no key out: the defaults are worked out again where it is read.
  if (inst.optimize.given) root["optimize"] = OptimizeJson(inst.optimize);
  // The defaults are not written: a file saved by the studio stays as short as it was.
  if (inst.viewing_zone != ViewingZoneOptions{}) root["viewing_zone"] = ViewingZoneJson(inst.viewing_zone);
  return root.dump(2) + "\n";
}

}  // namespace anamorph::optics
