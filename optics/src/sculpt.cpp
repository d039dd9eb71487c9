#include "anamorph/optics/sculpt.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/staging_dir.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/vertex_normals.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/povray_check.h"
#include "anamorph/optics/resolve_folds.h"
#include "anamorph/optics/verification.h"
#include "anamorph/optics/view_images.h"
#include "anamorph/optics/viewing_zone_png.h"
#include "json_util.h"
#include "viewing_zone_json.h"

namespace anamorph::optics {
namespace {

using Clock = std::chrono::steady_clock;

// Prints each stage (unless quiet) and records its duration under its key.
class StageTimer {
 public:
  StageTimer(bool quiet, std::map<std::string, double>& timing) : quiet_(quiet), timing_(timing) {}
  ~StageTimer() { Stop(); }
  void Start(const char* what, const char* key) {
    Stop();
    if (!quiet_) std::fprintf(stderr, "[sculpt] %s...\n", what);
    key_ = key;
    start_ = Clock::now();
  }
  void Stop() {
    if (!key_.empty()) timing_[key_] = std::chrono::duration<double>(Clock::now() - start_).count();
    key_.clear();
  }

 private:
  bool quiet_;
  std::map<std::string, double>& timing_;
  std::string key_;
  Clock::time_point start_;
};

void CheckViewerOutside(const OpticsScene& scene, const Eigen::Vector3d& eye, const std::string& file) {
  for (int e = 0; e < static_cast<int>(scene.elements().size()); ++e) {
    if (scene.elements()[e].closed && scene.Inside(e, eye)) {
      throw Error(file + ": viewer.eye is inside optical element \"" + scene.elements()[e].name +
                  "\"; move the eye outside it (or move the element)");
    }
  }
}

// The zone at its render size, with the floor the installation gives or
// the lowest point of what stands in the room.
ViewingZone EvaluateSculptZone(const SculptResult& r, const Installation& inst, const MeshScene& target_scene,
                               const MeshScene& deformed_scene) {
  const ViewingZoneOptions& z = inst.viewing_zone;
  CameraSpec viewer = inst.viewer;
  const Eigen::Vector2i size = z.RenderSize(viewer.width, viewer.height);
  viewer.width = size.x();
  viewer.height = size.y();
  double floor = mesh::BoundingBox(r.deformed.mesh.V).min().z();
  for (const OpticalElement& e : r.scene->elements()) floor = std::min(floor, mesh::BoundingBox(e.mesh.V).min().z());
  if (z.floor_z_mm) floor = *z.floor_z_mm;
  return EvaluateViewingZone(*r.scene, target_scene, deformed_scene, r.target, r.deformed.mesh.F, viewer, inst.trace,
                             z.grid, floor, z.floor_z_mm.has_value());
}

}  // namespace

void SculptOptions::Check() const {
  if (width < 0 || height < 0 || width > 16384 || height > 16384) {
    throw Error("render size " + std::to_string(width) + "x" + std::to_string(height) + ": each side must be in 8..16384");
  }
}

SculptResult ComputeSculpt(Installation inst, const SculptOptions& options) {
  options.Check();
  SculptResult result;
  result.povray = options.povray;
  StageTimer timer(options.quiet, result.timing_s);
  if (options.width > 0) inst.viewer.width = options.width;
  if (options.height > 0) inst.viewer.height = options.height;
  const std::string file = inst.file.filename().string();

  timer.Start("building the sculpture and the optics", "load");
  result.target = BuildTargetSculpture(inst);
  result.scene = std::make_unique<OpticsScene>(BuildOpticalElements(inst));
  CheckViewerOutside(*result.scene, inst.viewer.eye, file);

  timer.Start(("tracing " + std::to_string(result.target.NumVertices()) + " vertices").c_str(), "trace");
  const VertexPaths paths = TraceVertexPaths(*result.scene, inst.viewer.eye, result.target, inst.trace);
  if (inst.deformation.placement == VertexPlacement::kStereo) {
    timer.Start("tracing from both eyes", "trace_stereo");
    result.stereo = PlaceForBothEyes(*result.scene, inst.viewer, inst.deformation.ipd_mm, result.target, paths, inst.trace);
  }
  timer.Start("placing the deformed vertices", "place");
  result.deformed = PlaceDeformedVertices(result.target, paths, inst.deformation, result.scene.get(), inst.viewer.eye,
                                          result.stereo ? &*result.stereo : nullptr);
  if (result.deformed.mapped == 0) {
    throw Error(file + ": no vertex of the sculpture is seen through the optics from viewer.eye; move the sculpture "
                "behind the mirror (or beyond the lens) as seen from the eye");
  }

  timer.Start("looking for folds", "folds");
  result.folds = FindFolds(result.deformed.mesh);
  const Camera camera(inst.viewer);
  const MeshScene target_scene(result.target);  // the BVHs are shared with the zone
  timer.Start("rendering the intended view", "render_intended");
  result.intended = RenderIntended(target_scene, camera);
  if (inst.deformation.resolve_folds && !result.folds.folded_faces.empty()) {
    timer.Start("resolving folds along the eye's rays", "resolve_folds");
    std::vector<std::uint8_t> fixed;
    if (result.stereo) fixed = result.stereo->realisable;
    // A round may not raise E: a part moved along its ray may come into sight or hide another.
    const FoldCost energy = [&](const mesh::TriMesh& moved) {
      DeformResult candidate = result.deformed;
      candidate.mesh.V = moved.V;
      const ViewBuffer physical = RenderPhysical(*result.scene, MeshScene(candidate.mesh), camera, inst.trace);
      return FindArtifacts(result.target, candidate, paths, result.intended, physical, camera, inst.artifacts).E;
    };
    result.fold_resolution = ResolveFolds(paths, fixed, {}, energy, result.deformed.mesh, result.folds);
  }
  timer.Start("checking that the sculpture is closed", "edges");
  result.edges = mesh::AnalyseEdges(result.deformed.mesh.F, result.deformed.mesh.NumVertices());
  result.target_closed = mesh::AnalyseEdges(result.target.F, result.target.NumVertices()).Closed();

  timer.Start("rendering the physical view", "render_physical");
  const MeshScene deformed_scene(result.deformed.mesh);
  result.physical = RenderPhysical(*result.scene, deformed_scene, camera, inst.trace);
  timer.Start("comparing the views", "classify");
  result.stats = Verify(result.target, result.deformed.mesh.F, result.intended, result.physical, camera);
  result.artifacts = FindArtifacts(result.target, result.deformed, paths, result.intended, result.physical, camera,
                                   inst.artifacts);
  if (inst.viewing_zone.enabled) {
    timer.Start("verifying from the viewing zone", "viewing_zone");
    result.zone = EvaluateSculptZone(result, inst, target_scene, deformed_scene);
  }
  timer.Stop();
  result.installation = std::move(inst);
  return result;
}

namespace {

// Each optic as traced, beside the summary, and its entry in it.
nlohmann::json WriteOptics(const SculptResult& r, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "optics");
  nlohmann::json optics = nlohmann::json::array();
  for (size_t i = 0; i < r.scene->elements().size(); ++i) {
    const OpticalElement& e = r.scene->elements()[i];
    const ElementSpec& spec = r.installation.optics.at(i);
    mesh::SaveMesh(dir / "optics" / (e.name + ".ply"), e.mesh);
    nlohmann::json o = {{"name", e.name}, {"material", ToString(e.material)}, {"traced", e.IsAnalytic() ? "analytic" : "mesh"},
                        {"triangles", e.mesh.NumFaces()}, {"file", "optics/" + e.name + ".ply"}};
    o["ior"] = e.material == Material::kDielectric ? nlohmann::json(e.ior) : nlohmann::json(nullptr);
    // A prediction standing in for a mesh not made yet (a dome not scanned yet) says so.
    o["predicted"] = spec.predicted;
    if (!spec.mesh.empty()) o["mesh"] = std::filesystem::absolute(spec.TracedMesh()).lexically_normal().string();
    // A mirror measured by deflectometry is traced instead of its scan.
    o["measured"] = spec.measured;
    if (spec.predicted || spec.measured) o["instead_of"] = std::filesystem::absolute(spec.mesh).lexically_normal().string();
    optics.push_back(o);
  }
  return optics;
}

// The views, the error and artifact pictures, the masks and the side view.
void WriteViewImages(const SculptResult& r, const std::filesystem::path& dir) {
  const Camera camera(r.installation.viewer);
  const mesh::Faces& faces = r.deformed.mesh.F;
  WriteViewPng(dir / "view_intended.png", r.target.V, r.target.F, r.intended, camera);
  WriteViewPng(dir / "view_physical.png", r.target.V, faces, r.physical, camera);
  WriteErrorPng(dir / "error.png", r.stats, r.intended, r.physical);
  WriteArtifactPng(dir / "view_artifacts.png", r.target.V, faces, r.physical, camera, r.artifacts);
  std::vector<const mesh::TriMesh*> optic_meshes;
  for (const OpticalElement& e : r.scene->elements()) optic_meshes.push_back(&e.mesh);
  if (r.stereo) {
    const SideViewStereo volume{r.target.V, r.stereo->realisable, r.stereo->unserved};
    WriteSideViewPng(dir / "side_view.png", r.installation.viewer, optic_meshes, r.deformed.mesh, 768, &volume);
  } else {
    WriteSideViewPng(dir / "side_view.png", r.installation.viewer, optic_meshes, r.deformed.mesh);
  }
  WriteMaskPng(dir / "mask_R.png", r.artifacts, kReflection);
  WriteMaskPng(dir / "mask_O.png", r.artifacts, kOcclusion);
  WriteMaskPng(dir / "mask_P.png", r.artifacts, kPath);
}

nlohmann::json DeformationJson(const Installation& inst, const DeformResult& deformed) {
  return {{"delta", inst.deformation.delta ? nlohmann::json(*inst.deformation.delta) : nlohmann::json("auto")},
          {"mu", inst.deformation.mu}, {"max_bounces", inst.trace.max_bounces},
          {"smoothing", inst.trace.smoothing},
          {"unmapped", inst.deformation.unmapped == UnmappedPolicy::kKeep ? "keep" : "drop"},
          {"max_stretch", inst.deformation.max_stretch},
          {"keep_in_shadow", inst.deformation.keep_in_shadow},
          {"cap_torn", inst.deformation.cap_torn},
          {"resolve_folds", inst.deformation.resolve_folds},
          {"shadowed_vertices", deformed.shadowed_vertices},
          {"d_min_mm", deformed.d_min}, {"d_max_mm", deformed.d_max},
          {"target_diagonal_mm", deformed.diagonal}};
}

nlohmann::json FacesJson(const SculptResult& r) {
  const DeformResult& d = r.deformed;
  return {{"total", d.mesh.NumFaces()}, {"flipped", d.flipped_faces}, {"torn", d.torn_faces},
          {"dropped", d.dropped_faces}, {"stretched", d.stretched_faces},
          {"folded", r.folds.folded_faces.size()},
          // Caps close the torn borders (faces from first_cap_face on, seen edge-on).
          {"cap_faces", d.caps.cap_faces}, {"first_cap_face", d.caps.first_cap_face},
          {"torn_loops", d.caps.loops}, {"capped_loops", d.caps.capped_loops},
          {"uncapped_loops", d.caps.uncapped_loops},
          {"spikes_removed", d.caps.spikes_removed},
          // Closed as a surface (edges only): what a foundry needs before it casts without a wrap.
          {"border_edges", r.edges.border_edges}, {"border_loops", r.edges.border_loops},
          {"non_manifold_edges", r.edges.non_manifold_edges}, {"closed", r.edges.Closed()},
          {"target_closed", r.target_closed}};
}

// Folds left after resolution are named (face indices of sculpture.ply) so
// the artist knows before the foundry does; all of them in the CSV, the
// first few in the summary to keep it short.
nlohmann::json WriteFolds(const FoldReport& folds, const std::optional<FoldResolution>& resolved,
                          const std::filesystem::path& dir) {
  WriteTextAtomically(dir / "folded_faces.csv", FoldedFacesCsv(folds));
  nlohmann::json first = nlohmann::json::array();
  for (size_t k = 0; k < std::min<size_t>(folds.crossings.size(), 50); ++k) {
    first.push_back({folds.crossings[k].first, folds.crossings[k].second});
  }
  nlohmann::json j = {{"faces", folds.folded_faces.size()}, {"crossings", folds.crossings.size()},
                      {"first_crossings", first}, {"file", "folded_faces.csv"}};
  if (resolved) {
    j["resolution"] = {{"faces_before", resolved->folded_faces_before}, {"crossings_before", resolved->crossings_before},
                       {"moved_vertices", resolved->moved_vertices}, {"rounds", resolved->rounds},
                       {"E_before", resolved->cost_before}, {"E_after", resolved->cost_after}};
  }
  return j;
}

// Vertices no position serves for both eyes keep their delta/mu place: named, not hidden.
nlohmann::json WriteStereo(const SculptResult& r, const std::filesystem::path& dir) {
  const Installation& inst = r.installation;
  WriteTextAtomically(dir / "stereo_vertices.csv", StereoVerticesCsv(*r.stereo, r.deformed.mesh.V));
  WriteMaskPng(dir / "mask_D.png", r.artifacts, kDisparity);
  return {{"ipd_mm", inst.deformation.ipd_mm},
          {"blend", inst.deformation.stereo_blend},
          {"left_eye", ToJson(r.stereo->left_eye)},
          {"right_eye", ToJson(r.stereo->right_eye)},
          {"placed", r.deformed.stereo_placed},
          {"unrealisable", r.deformed.stereo_unrealisable},
          {"residual_median_mm", r.stereo->residual_median_mm},
          {"residual_max_mm", r.stereo->residual_max_mm},
          {"disparity_median_arcmin", r.stereo->disparity_median_arcmin},
          {"disparity_max_arcmin", r.stereo->disparity_max_arcmin},
          {"file", "stereo_vertices.csv"}};
}

}  // namespace

SculptSummary WriteSculptOutputs(const SculptResult& r, const std::filesystem::path& dir) {
  const Installation& inst = r.installation;
  const DeformResult& deformed = r.deformed;
  const VerificationStats& stats = r.stats;

  mesh::TriMesh sculpture = deformed.mesh;
  sculpture.N = mesh::VertexNormals(sculpture.V, sculpture.F);
  mesh::SaveMesh(dir / "sculpture.ply", sculpture);
  mesh::SaveMesh(dir / "target.ply", r.target);
  WriteViewImages(r, dir);

  const Eigen::AlignedBox3d box = mesh::BoundingBox(deformed.mesh.V);
  nlohmann::json summary;
  summary["installation"] = std::filesystem::absolute(inst.file).lexically_normal().string();
  summary["viewer"] = {{"eye", ToJson(inst.viewer.eye)}, {"look_at", ToJson(inst.viewer.look_at)},
                       {"up", ToJson(inst.viewer.up)}, {"fov_deg", inst.viewer.fov_deg}};
  summary["optics"] = WriteOptics(r, dir);
  summary["deformation"] = DeformationJson(inst, deformed);
  summary["vertices"] = {{"total", deformed.total}, {"mapped", deformed.mapped}, {"unmapped", deformed.unmapped},
                         {"tir", deformed.tir}, {"max_bounces_hit", deformed.max_bounces_hit},
                         {"failed", deformed.failed}};
  summary["faces"] = FacesJson(r);
  summary["folds"] = WriteFolds(r.folds, r.fold_resolution, dir);
  summary["sculpture"] = {{"file", "sculpture.ply"}, {"target_file", "target.ply"},
                          {"bbox_mm", {{"min", ToJson(box.min())}, {"max", ToJson(box.max())}, {"size", ToJson(box.sizes())}}}};
  summary["verification"] = {{"width", stats.width}, {"height", stats.height}, {"agreement", stats.agreement},
                             {"error_px_median", stats.error_px_median}, {"error_px_p95", stats.error_px_p95},
                             {"error_px_max", stats.error_px_max}, {"intended_pixels", stats.intended_pixels},
                             {"physical_pixels", stats.physical_pixels}, {"both_pixels", stats.both_pixels},
                             {"images", {"view_intended.png", "view_physical.png", "error.png"}}};
  if (r.povray) {
    const auto t0 = Clock::now();
    const PovrayView seen = RenderPhysicalViewWithPovray(inst, r.scene->elements(), deformed.mesh, inst.viewer, dir / "povray");
    const ImageErrors errors = PovrayImageErrors(r.intended.face, seen, r.target, deformed.mesh.F, inst.viewer);
    summary["verification"]["povray"] = {
        {"agreement", ImageAgreement(r.intended.face, seen.face, r.target, deformed.mesh.F, inst.viewer)},
        {"error_px_median", errors.median_px}, {"error_px_p95", errors.p95_px}, {"both_pixels", errors.both_pixels},
        {"scene", "povray/ids.pov"}, {"image", "povray/ids.png"}, {"barycentric_image", "povray/barycentric.png"},
        {"time_s", std::chrono::duration<double>(Clock::now() - t0).count()}};
  }
  summary["artifacts"] = ArtifactCountsJson(r.artifacts, inst.artifacts);
  summary["artifacts"]["images"] = {"view_artifacts.png", "side_view.png", "mask_R.png", "mask_O.png", "mask_P.png"};
  if (r.stereo) {
    summary["stereo"] = WriteStereo(r, dir);
    summary["artifacts"]["images"].push_back("mask_D.png");
  }
  if (r.zone) {
    WriteViewingZonePng(dir / "viewing_zone.png", *r.zone);
    summary["viewing_zone"] = ViewingZoneJson(*r.zone, "viewing_zone.png");
  } else {
    summary["viewing_zone"] = {{"enabled", false}};
  }
  summary["timing_s"] = r.timing_s;
  const std::string text = summary.dump(2) + "\n";
  WriteTextAtomically(dir / "summary.json", text);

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

SculptSummary RunSculpt(const std::filesystem::path& installation_file, const std::filesystem::path& out_dir,
                        const SculptOptions& options) {
  options.Check();
  const auto t0 = Clock::now();
  if (!options.quiet) std::fprintf(stderr, "[sculpt] reading %s...\n", installation_file.string().c_str());
  SculptResult result = ComputeSculpt(LoadInstallation(installation_file), options);
  if (!options.quiet) std::fprintf(stderr, "[sculpt] writing %s...\n", out_dir.string().c_str());
  StagingDir staging(out_dir);
  result.timing_s["total"] = std::chrono::duration<double>(Clock::now() - t0).count();
  const SculptSummary summary = WriteSculptOutputs(result, staging.path());
  staging.Commit();
  if (!options.quiet) {
    std::fprintf(stderr, "[sculpt] %d of %d vertices mapped; agreement %.4f, error median %.3f px, p95 %.3f px\n",
                 summary.mapped, result.deformed.total, summary.agreement, summary.error_px_median,
                 summary.error_px_p95);
    if (result.zone) {
      const SweetSpot& s = result.zone->sweet_spot;
      std::fprintf(stderr, "[sculpt] viewing zone: %d of %zu eye positions read right", result.zone->region.points,
                   result.zone->points.size());
      if (s.points > 0) {
        std::fprintf(stderr, "; sweet spot %.0f x %.0f mm centred on the floor at (%.0f, %.0f, %.0f) mm\n", s.width_mm,
                     s.depth_mm, s.centre_floor.x(), s.centre_floor.y(), s.centre_floor.z());
      } else {
        std::fprintf(stderr, "; no sweet spot: the design eye itself reads wrong\n");
      }
    }
    if (result.fold_resolution) {
      const FoldResolution& f = *result.fold_resolution;
      std::fprintf(stderr, "[sculpt] folds: %d faces passed through the sculpture; sliding %d vertices along their rays "
                   "left %d (E %.1f -> %.1f)\n", f.folded_faces_before, f.moved_vertices, f.folded_faces_after,
                   f.cost_before, f.cost_after);
    }
    if (!result.folds.folded_faces.empty()) {
      std::fprintf(stderr, "[sculpt] warning: the deformed sculpture passes through itself at %zu faces (%zu crossings; "
                   "folded_faces.csv names them)\n", result.folds.folded_faces.size(), result.folds.crossings.size());
    }
    if (result.target_closed && !result.edges.Closed()) {
      const DeformResult& d = result.deformed;
      std::fprintf(stderr, "[sculpt] warning: the target is closed but the deformed sculpture is not: %d open edges in %d "
                   "loops, %d non-manifold edges (%d faces torn, %d stretched, %d dropped); anamorph fab will have to "
                   "close it\n", result.edges.border_edges, result.edges.border_loops, result.edges.non_manifold_edges,
                   d.torn_faces, d.stretched_faces, d.dropped_faces);
    }
  }
  return summary;
}

}  // namespace anamorph::optics
