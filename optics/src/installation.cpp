#include "anamorph/optics/installation.h"

#include <algorithm>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/mesh/validate.h"
#include "anamorph/mesh/vertex_normals.h"
#include "anamorph/mesh/json_reader.h"
#include "torus_knot_json.h"

namespace anamorph::optics {
namespace {

constexpr double kDegree = M_PI / 180.0;

Placement ReadPlacement(JsonReader& parent) {
  Placement p;
  if (!parent.Has("transform")) return p;
  JsonReader r = parent.Object("transform");
  p.translate = r.Vector3("translate", p.translate);
  p.rotate_deg = r.Vector3("rotate_deg", p.rotate_deg);
  p.scale = r.Number("scale", 1.0);
  if (!(p.scale > 0)) r.Fail("scale", "must be > 0");
  r.Finish();
  return p;
}

// Lexically normal: an installation written for a folder that does not
// exist yet (optimize's output) names its meshes through "..".
std::filesystem::path Resolved(JsonReader& r, const std::string& key, const std::filesystem::path& base) {
  std::filesystem::path path = r.String(key);
  return path.is_relative() ? (base / path).lexically_normal() : path;
}

std::filesystem::path ResolvePath(JsonReader& r, const std::string& key, const std::filesystem::path& base) {
  const std::filesystem::path path = Resolved(r, key, base);
  if (!std::filesystem::exists(path)) {
    throw Error(r.Where(key) + " = \"" + r.String(key) + "\": file '" + path.string() +
                "' does not exist (relative paths start at the installation file's folder)");
  }
  return path;
}

ShapeSpec ReadShape(JsonReader r) {
  ShapeSpec s;
  s.type = ParseShapeType(r.String("type"), r.Where("type").substr(0, r.Where("type").size() - 5));
  switch (s.type) {
    case ShapeType::kPlane:
      s.width = r.Number("width");
      s.length = r.Number("length");
      break;
    case ShapeType::kDisk:
    case ShapeType::kSphere: s.radius = r.Number("radius"); break;
    case ShapeType::kSphericalCap:
      s.radius = r.Number("radius");
      s.aperture = r.Number("aperture");
      break;
    case ShapeType::kParaboloid:
      s.focal_length = r.Number("focal_length");
      s.aperture = r.Number("aperture");
      break;
    case ShapeType::kCylinder:
    case ShapeType::kCone:
      s.radius = r.Number("radius");
      s.height = r.Number("height");
      s.capped = r.Boolean("capped", true);
      break;
  }
  s.resolution = r.Integer("resolution", s.resolution);
  r.Finish();
  const std::string where = r.Where("type");
  s.Check(where.substr(0, where.size() - 5));
  return s;
}

mesh::TorusKnotOptions ReadTorusKnot(const nlohmann::json& shape, const std::string& where) {
  JsonReader r(shape, where);
  if (r.String("type") != "torus_knot") r.Fail("type", "the only generated sculpture is \"torus_knot\"");
  mesh::TorusKnotOptions k;
  ReadJsonObject(shape, where, k, {"type", "comment"});
  k.Check();
  return k;
}

void ReadViewer(JsonReader r, CameraSpec& viewer) {
  viewer.eye = r.Vector3("eye");
  viewer.look_at = r.Vector3("look_at");
  viewer.up = r.Vector3("up", viewer.up);
  viewer.fov_deg = r.Number("fov_deg", viewer.fov_deg);
  r.Finish();
}

void ReadDeformation(JsonReader r, Installation& inst) {
  if (r.Has("delta")) {
    const nlohmann::json& d = r.Raw("delta");
    if (d.is_string()) {
      if (d.get<std::string>() != "auto") r.Fail("delta", "must be a number > 0 or \"auto\"");
      inst.deformation.delta.reset();
    } else {
      inst.deformation.delta = r.Number("delta");
      if (!(*inst.deformation.delta > 0)) r.Fail("delta", "must be > 0 or \"auto\"");
    }
  }
  inst.deformation.mu = r.Number("mu", inst.deformation.mu);
  if (!(inst.deformation.mu > 0)) r.Fail("mu", "must be > 0");
  inst.trace.max_bounces = r.Integer("max_bounces", inst.trace.max_bounces);
  if (inst.trace.max_bounces < 1 || inst.trace.max_bounces > 64) r.Fail("max_bounces", "must be in 1..64");
  inst.trace.smoothing = r.Boolean("smoothing", inst.trace.smoothing);
  const std::string policy = r.String("unmapped", "keep");
  if (policy == "keep") inst.deformation.unmapped = UnmappedPolicy::kKeep;
  else if (policy == "drop") inst.deformation.unmapped = UnmappedPolicy::kDrop;
  else r.Fail("unmapped", "must be \"keep\" (vertices seen directly stay) or \"drop\" (their faces are removed)");
  inst.deformation.max_stretch = r.Number("max_stretch", inst.deformation.max_stretch);
  inst.deformation.keep_in_shadow = r.Boolean("keep_in_shadow", inst.deformation.keep_in_shadow);
  inst.deformation.cap_torn = r.Boolean("cap_torn", inst.deformation.cap_torn);
  inst.deformation.resolve_folds = r.Boolean("resolve_folds", inst.deformation.resolve_folds);
  const std::string placement = r.String("placement", "delta");
  if (placement == "stereo") inst.deformation.placement = VertexPlacement::kStereo;
  else if (placement != "delta") r.Fail("placement", "must be \"delta\" (delta/mu, for one eye) or \"stereo\" (where both eyes' rays meet)");
  inst.deformation.ipd_mm = r.Number("ipd_mm", inst.deformation.ipd_mm);
  inst.deformation.stereo_blend = r.Number("stereo_blend", inst.deformation.stereo_blend);
  try {
    inst.deformation.Check();
  } catch (const Error& e) {
    throw Error(r.where() + ": " + e.what());
  }
  if (!(inst.deformation.max_stretch == 0 || inst.deformation.max_stretch > 1)) {
    r.Fail("max_stretch", "must be > 1 (times the median stretch of faces on the same path) or 0 (no limit)");
  }
  r.Finish();
}

void ReadArtifacts(JsonReader r, ArtifactOptions& a) {
  a.w_reflection = r.Number("w0_reflection", a.w_reflection);
  a.w_occlusion = r.Number("w1_occlusion", a.w_occlusion);
  a.w_path = r.Number("w2_path", a.w_path);
  a.w_disparity = r.Number("w3_disparity", a.w_disparity);
  a.tolerance_px = r.Number("tolerance_px", a.tolerance_px);
  a.max_stretch = r.Number("max_stretch", a.max_stretch);
  r.Finish();
  try {
    a.Check();
  } catch (const Error& e) {
    throw Error(r.Where("") + " " + e.what());
  }
}

void ReadRender(JsonReader r, CameraSpec& viewer) {
  viewer.width = r.Integer("width", viewer.width);
  viewer.height = r.Integer("height", viewer.height);
  if (viewer.width < 8 || viewer.width > 16384) r.Fail("width", "must be in 8..16384");
  if (viewer.height < 8 || viewer.height > 16384) r.Fail("height", "must be in 8..16384");
  r.Finish();
}

// A per-axis limit given as one number for all axes or as [x, y, z].
Eigen::Vector3d ReadLimits(JsonReader& r, const std::string& key) {
  if (!r.Has(key)) return Eigen::Vector3d::Zero();
  if (r.Raw(key).is_number()) return Eigen::Vector3d::Constant(r.Number(key));
  return r.Vector3(key);
}

Interval ReadInterval(JsonReader& r, const std::string& key) {
  const nlohmann::json& j = r.Raw(key);
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) {
    r.Fail(key, "must be [min, max], two numbers");
  }
  return {j[0].get<double>(), j[1].get<double>()};
}

// "half_extent_mm" [h, v, d] and "points" [nh, nv, nd] of a viewing-zone grid.
void ReadZoneGrid(JsonReader& r, ViewingZoneGrid& g) {
  g.half_extent_mm = r.Vector3("half_extent_mm", g.half_extent_mm);
  if (r.Has("points")) {
    const nlohmann::json& j = r.Raw("points");
    if (!j.is_array() || j.size() != 3) r.Fail("points", "must be three whole numbers [horizontal, vertical, depth]");
    for (int a = 0; a < 3; ++a) {
      if (!j[a].is_number_integer() || j[a].get<std::int64_t>() < 1 || j[a].get<std::int64_t>() > 31) {
        r.Fail("points", "must be three whole numbers [horizontal, vertical, depth], each odd and in 1..31");
      }
      g.points[a] = static_cast<int>(j[a].get<std::int64_t>());
    }
  }
}

void ReadViewingZone(JsonReader r, ViewingZoneOptions& z) {
  z.enabled = r.Boolean("enabled", z.enabled);
  ReadZoneGrid(r, z.grid);
  z.width = r.Integer("width", z.width);
  z.height = r.Integer("height", z.height);
  if (r.Has("floor_z_mm")) z.floor_z_mm = r.Number("floor_z_mm");
  r.Finish();
  z.Check(r.where());
}

MoveLimits ReadMoveLimits(JsonReader r) {
  MoveLimits m;
  m.translate_mm = ReadLimits(r, "translate_mm");
  m.rotate_deg = ReadLimits(r, "rotate_deg");
  r.Finish();
  return m;
}

void ReadOptimize(JsonReader r, OptimizeSpec& o) {
  o.given = true;
  if (r.Has("delta")) o.delta = ReadInterval(r, "delta");
  if (r.Has("mu")) o.mu = ReadInterval(r, "mu");
  if (r.Has("viewer")) {
    JsonReader v = r.Object("viewer");
    o.viewer_translate_mm = ReadLimits(v, "translate_mm");
    v.Finish();
  }
  if (r.Has("sculpture")) {
    JsonReader sculpture = r.Object("sculpture");
    o.sculpture_depth_mm = sculpture.Number("depth_mm", 0.0);
    o.sculpture = ReadMoveLimits(std::move(sculpture));
  }
  if (r.Has("optics")) o.optics = ReadMoveLimits(r.Object("optics"));
  if (r.Has("workspace")) {
    JsonReader w = r.Object("workspace");
    o.workspace = Eigen::AlignedBox3d(w.Vector3("min"), w.Vector3("max"));
    w.Finish();
  }
  if (r.Has("max_size_mm")) o.max_size_mm = r.Number("max_size_mm");
  o.min_coverage = r.Number("min_coverage", o.min_coverage);
  o.budget = r.Integer("budget", o.budget);
  o.seed = r.Integer("seed", o.seed);
  if (r.Has("zone")) {
    JsonReader z = r.Object("zone");
    o.zone.enabled = z.Boolean("enabled", true);
    ReadZoneGrid(z, o.zone.grid);
    z.Finish();
  }
  r.Finish();
  const std::string where = r.Where("x");
  o.Check(where.substr(0, where.size() - 2));
}

// "mesh", or while that file does not exist, its stand-in "predicted_mesh"
// (marked as predicted, never mistaken for the real one); "measured_mesh"
// instead of both once it exists.
void ReadElementMesh(JsonReader& r, const std::filesystem::path& base, ElementSpec& e) {
  if (r.Has("measured_mesh")) {
    e.measured_mesh = Resolved(r, "measured_mesh", base);
    e.measured = std::filesystem::exists(e.measured_mesh);
  }
  if (!r.Has("predicted_mesh")) {
    if (e.measured) {
      e.mesh = Resolved(r, "mesh", base);
      return;
    }
    e.mesh = ResolvePath(r, "mesh", base);
    return;
  }
  e.mesh = Resolved(r, "mesh", base);
  e.predicted_mesh = Resolved(r, "predicted_mesh", base);
  if (e.measured || std::filesystem::exists(e.mesh)) return;
  e.predicted = true;
  if (!std::filesystem::exists(e.predicted_mesh)) {
    throw Error(r.Where("mesh") + " = \"" + r.String("mesh") + "\": file '" + e.mesh.string() +
                "' does not exist, and neither does its stand-in \"predicted_mesh\": \"" + r.String("predicted_mesh") +
                "\" ('" + e.predicted_mesh.string() +
                "'); scan the mirror, or predict it: commands given a piece folder write press/predicted_dome.ply "
                "from the piece's press.json (restore press.json if it is gone), `anamorph press dome CONFIG --out FILE` "
                "writes one anywhere");
  }
}

ElementSpec ReadElement(JsonReader r, const std::filesystem::path& base, int index) {
  ElementSpec e;
  e.name = r.String("name", "element" + std::to_string(index));
  if (e.name.empty() || e.name.find_first_of("/\\") != std::string::npos || e.name[0] == '.') {
    r.Fail("name", "must be a non-empty file-name-safe word (no slashes, not starting with '.')");
  }
  const std::string material = r.String("material");
  if (material == "mirror") e.material = Material::kMirror;
  else if (material == "dielectric") e.material = Material::kDielectric;
  else r.Fail("material", "must be \"mirror\" or \"dielectric\"");
  if (e.material == Material::kDielectric) {
    e.ior = r.Number("ior");
    if (!(e.ior >= 1.0 && e.ior < 5.0)) r.Fail("ior", "must be in [1, 5) (glass 1.5, water 1.33)");
  }
  const bool has_mesh = r.Has("mesh"), has_shape = r.Has("shape");
  if (has_mesh == has_shape) r.Fail(has_mesh ? "shape" : "mesh", "give exactly one of \"mesh\" (a file) or \"shape\" (built-in)");
  if (has_mesh) ReadElementMesh(r, base, e);
  if (has_shape && r.Has("predicted_mesh")) r.Fail("predicted_mesh", "stands in for a \"mesh\" file not made yet; a built-in \"shape\" needs none");
  if (has_shape && r.Has("measured_mesh")) r.Fail("measured_mesh", "is a measurement of a \"mesh\" file's mirror; a built-in \"shape\" is exact already");
  if (r.Has("measured_mesh") && e.material != Material::kMirror) r.Fail("measured_mesh", "deflectometry measures mirrors; this optic is a dielectric");
  if (has_shape) e.shape = ReadShape(r.Object("shape"));
  const std::string trace = r.String("trace", "analytic");
  if (trace != "analytic" && trace != "mesh") r.Fail("trace", "must be \"analytic\" or \"mesh\"");
  e.analytic = has_shape && trace == "analytic";
  if (has_mesh && r.Has("trace") && trace == "analytic") r.Fail("trace", "a mesh file can only be traced as \"mesh\"");
  e.placement = ReadPlacement(r);
  r.Finish();
  if (e.material == Material::kDielectric && e.shape && !e.shape->IsClosed()) {
    throw Error(r.Where("shape") + ": a dielectric must bound a volume; this " + ToString(e.shape->type) +
                " is open (use a sphere, or a cylinder or cone with \"capped\": true)");
  }
  return e;
}

bool IsClosedMesh(const mesh::TriMesh& m) {
  // Every undirected edge used by exactly two faces, in opposite directions.
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < m.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) directed[{m.F(f, k), m.F(f, (k + 1) % 3)}]++;
  }
  for (const auto& [edge, count] : directed) {
    const auto twin = directed.find({edge.second, edge.first});
    if (count != 1 || twin == directed.end() || twin->second != 1) return false;
  }
  return true;
}

// nlohmann reports "number overflow parsing '1e400'" without a place: find
// the token and the key before it, so the user learns where it is.
std::string DescribeNumberOverflow(const std::string& text, const std::filesystem::path& file, const std::string& what) {
  const size_t q0 = what.find('\''), q1 = what.rfind('\'');
  const std::string token = q0 != std::string::npos && q1 > q0 ? what.substr(q0 + 1, q1 - q0 - 1) : "";
  const size_t at = token.empty() ? std::string::npos : text.find(token);
  if (at == std::string::npos) return "installation file '" + file.string() + "': " + what;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  const size_t key_end = text.rfind('"', at), key_start = key_end == std::string::npos ? key_end : text.rfind('"', key_end - 1);
  const std::string key = key_start == std::string::npos ? "?" : text.substr(key_start + 1, key_end - key_start - 1);
  return file.filename().string() + " line " + std::to_string(line) + ": \"" + key + "\" = " + token +
         " is not a finite number; give a finite value";
}

}  // namespace

Eigen::Affine3d Placement::WorldFromLocal() const { return mesh::MakeSimilarity(translate, rotate_deg * kDegree, scale); }

Installation LoadInstallation(const std::filesystem::path& file) {
  return ParseInstallation(ReadFileBytes(file, "installation file '" + file.string() + "'"), file);
}

Installation ParseInstallation(const std::string& text, const std::filesystem::path& file) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("installation file '" + file.string() + "' is not valid JSON: " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    throw Error(DescribeNumberOverflow(text, file, e.what()));
  }
  Installation inst;
  inst.file = file;
  const std::filesystem::path base = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  JsonReader r(root, file.filename().string());
  ReadViewer(r.Object("viewer"), inst.viewer);
  {
    JsonReader s = r.Object("sculpture");
    const bool has_mesh = s.Has("mesh"), has_shape = s.Has("shape");
    if (has_mesh == has_shape) s.Fail(has_mesh ? "shape" : "mesh", "give exactly one of \"mesh\" (a file) or \"shape\"");
    if (has_mesh) inst.sculpture.mesh = ResolvePath(s, "mesh", base);
    if (has_shape) inst.sculpture.torus_knot = ReadTorusKnot(s.Raw("shape"), s.Where("shape"));
    inst.sculpture.placement = ReadPlacement(s);
    s.Finish();
  }
  const nlohmann::json& optics = r.Raw("optics");
  if (!optics.is_array() || optics.empty()) r.Fail("optics", "must be a non-empty array of optical elements");
  for (size_t i = 0; i < optics.size(); ++i) {
    inst.optics.push_back(ReadElement(JsonReader(optics[i], r.Where("optics") + "[" + std::to_string(i) + "]"), base,
                                      static_cast<int>(i)));
    for (size_t j = 0; j < i; ++j) {
      if (inst.optics[j].name == inst.optics[i].name) {
        throw Error(r.Where("optics") + "[" + std::to_string(i) + "].name = \"" + inst.optics[i].name +
                    "\": names must be unique (optics[" + std::to_string(j) + "] has it too)");
      }
    }
  }
  if (r.Has("deformation")) ReadDeformation(r.Object("deformation"), inst);
  if (r.Has("render")) ReadRender(r.Object("render"), inst.viewer);
  if (r.Has("artifacts")) ReadArtifacts(r.Object("artifacts"), inst.artifacts);
  if (r.Has("optimize")) ReadOptimize(r.Object("optimize"), inst.optimize);
  if (r.Has("viewing_zone")) ReadViewingZone(r.Object("viewing_zone"), inst.viewing_zone);
  r.Finish();
  inst.viewer.Check();
  return inst;
}

mesh::TriMesh LoadLocalSculpture(const Installation& inst) {
  mesh::TriMesh local = inst.sculpture.torus_knot ? mesh::MakeTorusKnot(*inst.sculpture.torus_knot)
                                                  : mesh::LoadMesh(inst.sculpture.mesh);
  mesh::ValidateMesh(local, inst.file.filename().string() + ": sculpture", {.allow_degenerate_faces = true});
  return local;
}

mesh::TriMesh BuildTargetSculpture(const Installation& inst) {
  return mesh::Transformed(LoadLocalSculpture(inst), inst.sculpture.placement.WorldFromLocal());
}

std::vector<const ElementSpec*> PredictedOptics(const Installation& inst) {
  std::vector<const ElementSpec*> predicted;
  for (const ElementSpec& e : inst.optics) {
    if (e.predicted) predicted.push_back(&e);
  }
  return predicted;
}

std::vector<OpticalElement> BuildOpticalElements(const Installation& inst) {
  std::vector<OpticalElement> elements;
  for (size_t i = 0; i < inst.optics.size(); ++i) {
    const ElementSpec& spec = inst.optics[i];
    const std::string where = inst.file.filename().string() + ": optics[" + std::to_string(i) + "] (" + spec.name + ")";
    OpticalElement e;
    e.name = spec.name;
    e.material = spec.material;
    e.ior = spec.material == Material::kDielectric ? spec.ior : 1.0;
    const Eigen::Affine3d world_from_local = spec.placement.WorldFromLocal();
    mesh::TriMesh local;
    if (spec.shape) {
      local = TessellateShape(*spec.shape);
      e.closed = spec.shape->IsClosed();
      if (spec.analytic) {
        e.patches = ShapePatches(*spec.shape);
        for (auto& p : e.patches) p.SetWorldFromLocal(world_from_local);
      }
    } else {
      local = mesh::LoadMesh(spec.TracedMesh());
      mesh::ValidateMesh(local, where + (spec.predicted ? " (predicted)" : ""), {.allow_degenerate_faces = true});
      if (!local.HasNormals()) local.N = mesh::VertexNormals(local.V, local.F);
      e.closed = IsClosedMesh(local);
      if (spec.material == Material::kDielectric && !e.closed) {
        throw Error(where + ": mesh '" + spec.TracedMesh().string() +
                    "' is not closed, but a dielectric must bound a volume; close its holes first (anamorph fab can repair it)");
      }
      if (e.closed && mesh::SignedVolume(local.V, local.F) < 0) local.F.col(1).swap(local.F.col(2));  // outward
    }
    e.mesh = mesh::Transformed(local, world_from_local);
    elements.push_back(std::move(e));
  }
  return elements;
}

}  // namespace anamorph::optics
