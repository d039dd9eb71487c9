#include "anamorph/optics/sculpt.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/vertex_normals.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/staging_dir.h"
#include "anamorph/optics/verification.h"
#include "anamorph/optics/view_images.h"

namespace anamorph::optics {
namespace {

using Clock = std::chrono::steady_clock;

class StageTimer {
 public:
  explicit StageTimer(bool quiet) : quiet_(quiet) {}
  void Start(const char* what) {
    if (!quiet_) std::fprintf(stderr, "[sculpt] %s...\n", what);
    name_ = what;
    start_ = Clock::now();
  }
  void Stop(nlohmann::json& timing, const char* key) {
    timing[key] = std::chrono::duration<double>(Clock::now() - start_).count();
  }

 private:
  bool quiet_;
  const char* name_ = "";
  Clock::time_point start_;
};

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void CheckViewerOutside(const OpticsScene& scene, const Eigen::Vector3d& eye, const std::string& file) {
  for (int e = 0; e < static_cast<int>(scene.elements().size()); ++e) {
    if (scene.elements()[e].closed && scene.Inside(e, eye)) {
      throw Error(file + ": viewer.eye is inside optical element \"" + scene.elements()[e].name +
                  "\"; move the eye outside it (or move the element)");
    }
  }
}

}  // namespace

void SculptOptions::Check() const {
  if (width < 0 || height < 0 || width > 16384 || height > 16384) {
    throw Error("render size " + std::to_string(width) + "x" + std::to_string(height) + ": each side must be in 8..16384");
  }
}

SculptSummary RunSculpt(const std::filesystem::path& installation_file, const std::filesystem::path& out_dir,
                        const SculptOptions& options) {
  options.Check();
  nlohmann::json timing;
  StageTimer timer(options.quiet);
  const auto t0 = Clock::now();

  timer.Start("reading the installation");
  Installation inst = LoadInstallation(installation_file);
  if (options.width > 0) inst.viewer.width = options.width;
  if (options.height > 0) inst.viewer.height = options.height;
  const mesh::TriMesh target = BuildTargetSculpture(inst);
  std::vector<OpticalElement> elements = BuildOpticalElements(inst);
  timer.Stop(timing, "load");
  const std::string file = inst.file.filename().string();

  timer.Start("building the optics scene");
  const OpticsScene scene(std::move(elements));
  CheckViewerOutside(scene, inst.viewer.eye, file);
  timer.Stop(timing, "build_optics");

  timer.Start(("tracing " + std::to_string(target.NumVertices()) + " vertices").c_str());
  const VertexPaths paths = TraceVertexPaths(scene, inst.viewer.eye, target, inst.trace);
  timer.Stop(timing, "trace");
  timer.Start("placing the deformed vertices");
  DeformResult deformed = PlaceDeformedVertices(target, paths, inst.deformation);
  timer.Stop(timing, "place");
  if (deformed.mapped == 0) {
    throw Error(file + ": no vertex of the sculpture is seen through the optics from viewer.eye; move the sculpture "
                "behind the mirror (or beyond the lens) as seen from the eye");
  }

  timer.Start("rendering the verification views");
  const Camera camera(inst.viewer);
  const MeshScene target_scene(target);
  const MeshScene deformed_scene(deformed.mesh);
  const ViewBuffer intended = RenderIntended(target_scene, camera);
  timer.Stop(timing, "render_intended");
  const auto t_phys = Clock::now();
  const ViewBuffer physical = RenderPhysical(scene, deformed_scene, camera, inst.trace);
  timing["render_physical"] = std::chrono::duration<double>(Clock::now() - t_phys).count();
  const VerificationStats stats = Verify(target, deformed.mesh.F, intended, physical, camera);
  const ArtifactReport artifacts = FindArtifacts(target, deformed, paths, intended, physical, camera, inst.artifacts);

  timer.Start(("writing " + out_dir.string()).c_str());
  StagingDir staging(out_dir);
  const std::filesystem::path dir = staging.path();
  mesh::TriMesh sculpture = deformed.mesh;
  sculpture.N = mesh::VertexNormals(sculpture.V, sculpture.F);
  mesh::SaveMesh(dir / "sculpture.ply", sculpture);
  mesh::SaveMesh(dir / "target.ply", target);
  std::filesystem::create_directories(dir / "optics");
  nlohmann::json optics = nlohmann::json::array();
  for (const OpticalElement& e : scene.elements()) {
    mesh::SaveMesh(dir / "optics" / (e.name + ".ply"), e.mesh);
    nlohmann::json o = {{"name", e.name}, {"material", ToString(e.material)}, {"traced", e.IsAnalytic() ? "analytic" : "mesh"},
                        {"triangles", e.mesh.NumFaces()}, {"file", "optics/" + e.name + ".ply"}};
    o["ior"] = e.material == Material::kDielectric ? nlohmann::json(e.ior) : nlohmann::json(nullptr);
    optics.push_back(o);
  }
  WriteViewPng(dir / "view_intended.png", target.V, target.F, intended, camera);
  WriteViewPng(dir / "view_physical.png", target.V, deformed.mesh.F, physical, camera);
  WriteErrorPng(dir / "error.png", stats, intended, physical);
  WriteArtifactPng(dir / "view_artifacts.png", target.V, deformed.mesh.F, physical, camera, artifacts);
  std::vector<const mesh::TriMesh*> optic_meshes;
  for (const OpticalElement& e : scene.elements()) optic_meshes.push_back(&e.mesh);
  WriteSideViewPng(dir / "side_view.png", inst.viewer, optic_meshes, deformed.mesh);
  WriteMaskPng(dir / "mask_R.png", artifacts, kReflection);
  WriteMaskPng(dir / "mask_O.png", artifacts, kOcclusion);
  WriteMaskPng(dir / "mask_P.png", artifacts, kPath);

  const Eigen::AlignedBox3d box = mesh::BoundingBox(deformed.mesh.V);
  nlohmann::json summary;
  summary["installation"] = std::filesystem::absolute(inst.file).lexically_normal().string();
  summary["viewer"] = {{"eye", Vec(inst.viewer.eye)}, {"look_at", Vec(inst.viewer.look_at)},
                       {"up", Vec(inst.viewer.up)}, {"fov_deg", inst.viewer.fov_deg}};
  summary["optics"] = optics;
  summary["deformation"] = {{"delta", inst.deformation.delta ? nlohmann::json(*inst.deformation.delta) : nlohmann::json("auto")},
                            {"mu", inst.deformation.mu}, {"max_bounces", inst.trace.max_bounces},
                            {"smoothing", inst.trace.smoothing},
                            {"unmapped", inst.deformation.unmapped == UnmappedPolicy::kKeep ? "keep" : "drop"},
                            {"d_min_mm", deformed.d_min}, {"d_max_mm", deformed.d_max},
                            {"target_diagonal_mm", deformed.diagonal}};
  summary["vertices"] = {{"total", deformed.total}, {"mapped", deformed.mapped}, {"unmapped", deformed.unmapped},
                         {"tir", deformed.tir}, {"max_bounces_hit", deformed.max_bounces_hit},
                         {"failed", deformed.failed}};
  summary["faces"] = {{"total", deformed.mesh.NumFaces()}, {"flipped", deformed.flipped_faces}, {"torn", deformed.torn_faces},
                      {"dropped", deformed.dropped_faces}};
  summary["sculpture"] = {{"file", "sculpture.ply"}, {"target_file", "target.ply"},
                          {"bbox_mm", {{"min", Vec(box.min())}, {"max", Vec(box.max())}, {"size", Vec(box.sizes())}}}};
  summary["verification"] = {{"width", stats.width}, {"height", stats.height}, {"agreement", stats.agreement},
                             {"error_px_median", stats.error_px_median}, {"error_px_p95", stats.error_px_p95},
                             {"error_px_max", stats.error_px_max}, {"intended_pixels", stats.intended_pixels},
                             {"physical_pixels", stats.physical_pixels}, {"both_pixels", stats.both_pixels},
                             {"images", {"view_intended.png", "view_physical.png", "error.png"}}};
  summary["artifacts"] = {{"R", artifacts.R}, {"O", artifacts.O}, {"P", artifacts.P}, {"E", artifacts.E},
                          {"weights", {{"w0_reflection", inst.artifacts.w_reflection},
                                       {"w1_occlusion", inst.artifacts.w_occlusion},
                                       {"w2_path", inst.artifacts.w_path}}},
                          {"tolerance_px", inst.artifacts.tolerance_px},
                          {"stretched_faces", artifacts.stretched_faces},
                          {"images", {"view_artifacts.png", "side_view.png", "mask_R.png", "mask_O.png", "mask_P.png"}}};
  timing["total"] = std::chrono::duration<double>(Clock::now() - t0).count();
  summary["timing_s"] = timing;
  const std::string text = summary.dump(2) + "\n";
  WriteTextAtomically(dir / "summary.json", text);
  staging.Commit();
  if (!options.quiet) {
    std::fprintf(stderr, "[sculpt] %d of %d vertices mapped; agreement %.4f, error median %.3f px, p95 %.3f px\n",
                 deformed.mapped, deformed.total, stats.agreement, stats.error_px_median, stats.error_px_p95);
  }
  SculptSummary result;
  result.json = text;
  result.agreement = stats.agreement;
  result.error_px_median = stats.error_px_median;
  result.error_px_p95 = stats.error_px_p95;
  result.error_px_max = stats.error_px_max;
  result.mapped = deformed.mapped;
  result.unmapped = deformed.unmapped;
  return result;
}

}  // namespace anamorph::optics
