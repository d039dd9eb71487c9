#include "anamorph/optics/artifact_energy.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/stereo_placement.h"
#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {
namespace {

constexpr size_t kCacheEntries = 8;

void AppendPlacement(std::vector<double>& key, const Placement& p) {
  key.insert(key.end(), {p.translate.x(), p.translate.y(), p.translate.z(), p.rotate_deg.x(), p.rotate_deg.y(),
                         p.rotate_deg.z(), p.scale});
}

// Everything the traced geometry depends on.
std::vector<double> GeometryKey(const Installation& inst) {
  std::vector<double> key = {inst.viewer.eye.x(), inst.viewer.eye.y(), inst.viewer.eye.z(),
                             inst.viewer.look_at.x(), inst.viewer.look_at.y(), inst.viewer.look_at.z()};
  AppendPlacement(key, inst.sculpture.placement);
  for (const ElementSpec& e : inst.optics) AppendPlacement(key, e.placement);
  // Whatever the placement: a preview places the target for both eyes always.
  key.push_back(inst.deformation.ipd_mm);
  return key;
}

// Lengths in messages to 0.1 mm: finer digits mean nothing to the person reading them.

bool SameOpticsPlacement(const Installation& a, const Installation& b) {
  for (size_t i = 0; i < a.optics.size(); ++i) {
    const Placement &p = a.optics[i].placement, &q = b.optics[i].placement;
    if (p.translate != q.translate || p.rotate_deg != q.rotate_deg || p.scale != q.scale) return false;
  }
  return true;
}

bool EyeInsideAnOptic(const OpticsScene& scene, const Eigen::Vector3d& eye) {
  for (int e = 0; e < static_cast<int>(scene.elements().size()); ++e) {
    if (scene.elements()[e].closed && scene.Inside(e, eye)) return true;
  }
  return false;
}

}  // namespace

struct ArtifactEnergy::Geometry {
  std::shared_ptr<const OpticsScene> scene;
  CameraSpec viewer;
  mesh::TriMesh target;  // world frame
  VertexPaths paths;
  double ipd_mm = 0;
  ViewBuffer intended;
  int intended_pixels = 0;
  // optimize.zone: the other eyes outside every closed optic, and the target seen from each.
  std::vector<CameraSpec> zone_cameras;
  std::vector<ViewBuffer> zone_intended;
  int zone_eyes = 0;  // the design eye included

  // Both eyes' rays, traced when first needed (stereo placement, or a
  // preview): an optimisation with delta/mu never pays for them.
  const std::shared_ptr<const StereoPlacement>& Stereo(const TraceOptions& trace) const {
    std::call_once(stereo_once_, [&] {
      stereo_ = std::make_shared<const StereoPlacement>(PlaceForBothEyes(*scene, viewer, ipd_mm, target, paths, trace));
    });
    return stereo_;
  }

 private:
  mutable std::once_flag stereo_once_;
  mutable std::shared_ptr<const StereoPlacement> stereo_;
};

double ConstraintViolation(const Evaluation& e, const EnergyConstraints& c, std::string* why) {
  double violation = 0;
  const auto violate = [&](double amount, const std::string& what) {
    if (amount <= 0) return;
    if (why && violation == 0) *why = what;
    violation += amount;
  };
  violate(e.mapped < c.min_mapped ? double(c.min_mapped - e.mapped) / std::max(1, c.min_mapped) : 0,
          "only " + std::to_string(e.mapped) + " vertices are seen through the optics (need " +
              std::to_string(c.min_mapped) + ")");
  violate(e.intended_pixels < c.min_intended_pixels
              ? double(c.min_intended_pixels - e.intended_pixels) / std::max(1, c.min_intended_pixels)
              : 0,
          "the intended view shrank to " + std::to_string(e.intended_pixels) + " pixels (need " +
              std::to_string(c.min_intended_pixels) + ")");
  if (e.box.isEmpty()) {
    violate(1, "the deformed sculpture is empty");
    return violation;
  }
  if (c.workspace) {
    const double scale = c.workspace->sizes().norm();
    const double outside = (c.workspace->min() - e.box.min()).cwiseMax(0).sum() + (e.box.max() - c.workspace->max()).cwiseMax(0).sum();
    violate(outside / scale, "the deformed sculpture leaves the workspace box by " + Millimetres(outside));
  }
  if (c.max_size_mm) {
    const double size = e.box.sizes().maxCoeff();
    violate((size - *c.max_size_mm) / *c.max_size_mm,
            "the deformed sculpture is " + Millimetres(size) + " long (max_size_mm " + Str(*c.max_size_mm) + ")");
  }
  return violation;
}

ArtifactEnergy::ArtifactEnergy(const Installation& base, int width, int height) : base_(base) {
  if (width > 0) base_.viewer.width = width;
  if (height > 0) base_.viewer.height = height;
  base_.viewer.Check();
  local_sculpture_ = LoadLocalSculpture(base_);
  base_scene_ = std::make_shared<OpticsScene>(BuildOpticalElements(base_));
}

ArtifactEnergy::~ArtifactEnergy() = default;

std::shared_ptr<const ArtifactEnergy::Geometry> ArtifactEnergy::GeometryFor(const Installation& candidate) const {
  const std::vector<double> key = GeometryKey(candidate);
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    const auto found = cache_.find(key);
    if (found != cache_.end()) return found->second;
  }
  auto g = std::make_shared<Geometry>();
  g->scene = SameOpticsPlacement(candidate, base_) ? base_scene_
                                                    : std::make_shared<OpticsScene>(BuildOpticalElements(candidate));
  g->viewer = base_.viewer;
  g->viewer.eye = candidate.viewer.eye;
  g->viewer.look_at = candidate.viewer.look_at;
  g->target = mesh::Transformed(local_sculpture_, candidate.sculpture.placement.WorldFromLocal());
  g->paths = TraceVertexPaths(*g->scene, g->viewer.eye, g->target, base_.trace);
  g->ipd_mm = candidate.deformation.ipd_mm;
  if (candidate.deformation.placement == VertexPlacement::kStereo) g->Stereo(base_.trace);  // before it is shared
  g->intended = RenderIntended(MeshScene(g->target), Camera(g->viewer));
  g->intended_pixels = static_cast<int>(std::count_if(g->intended.face.begin(), g->intended.face.end(), [](int f) { return f >= 0; }));
  if (base_.optimize.zone.enabled) {
    g->zone_eyes = 1;
    const MeshScene target_scene(g->target);
    for (const CameraSpec& c : ZoneCameras(base_.optimize.zone.grid, g->viewer)) {
      if (c.eye == g->viewer.eye || EyeInsideAnOptic(*g->scene, c.eye)) continue;  // the design eye's E is E itself
      g->zone_cameras.push_back(c);
      g->zone_intended.push_back(RenderIntended(target_scene, Camera(c)));
      ++g->zone_eyes;
    }
  }
  std::lock_guard<std::mutex> lock(cache_mutex_);
  if (cache_.emplace(key, g).second) {
    cache_order_.push_back(key);
    if (cache_order_.size() > kCacheEntries) {
      cache_.erase(cache_order_.front());
      cache_order_.erase(cache_order_.begin());
    }
  }
  return g;
}

void ArtifactEnergy::EvaluateInto(const Geometry& g, const Installation& candidate, Preview& p, bool zone) const {
  p.camera = g.viewer;
  const bool stereo = candidate.deformation.placement == VertexPlacement::kStereo;
  p.deformed = PlaceDeformedVertices(g.target, g.paths, candidate.deformation, g.scene.get(), g.viewer.eye,
                                     stereo ? g.Stereo(base_.trace).get() : nullptr);
  Evaluation& e = p.evaluation;
  e.mapped = p.deformed.mapped;
  e.total = p.deformed.total;
  e.intended_pixels = g.intended_pixels;
  e.d_min = p.deformed.d_min;
  e.diagonal = p.deformed.diagonal;
  if (p.deformed.mapped == 0 || p.deformed.mesh.NumFaces() == 0) return;  // box stays empty: infeasible
  e.box = mesh::BoundingBox(p.deformed.mesh.V);
  const Camera camera(g.viewer);
  const MeshScene deformed_scene(p.deformed.mesh);  // one BVH for every eye
  p.physical = RenderPhysical(*g.scene, deformed_scene, camera, base_.trace);
  p.artifacts = FindArtifacts(g.target, p.deformed, g.paths, g.intended, p.physical, camera, base_.artifacts);
  e.R = p.artifacts.R;
  e.O = p.artifacts.O;
  e.P = p.artifacts.P;
  e.D = p.artifacts.D;
  e.E = p.artifacts.E;
  e.E_zone = e.E;
  if (!zone || g.zone_eyes == 0) return;
  // The sculpture placed for the design eye, judged from the others: the
  // dominant paths stay those of the design eye's vertex paths.
  double sum = e.E;
  for (size_t n = 0; n < g.zone_cameras.size(); ++n) {
    const Camera moved(g.zone_cameras[n]);
    const ViewBuffer physical = RenderPhysical(*g.scene, deformed_scene, moved, base_.trace);
    sum += FindArtifacts(g.target, p.deformed, g.paths, g.zone_intended[n], physical, moved, base_.artifacts).E;
  }
  e.zone_eyes = g.zone_eyes;
  e.E_zone = sum / g.zone_eyes;
}

ArtifactEnergy::Preview ArtifactEnergy::EvaluatePreview(const Installation& candidate) const {
  const std::shared_ptr<const Geometry> g = GeometryFor(candidate);
  Preview p;
  EvaluateInto(*g, candidate, p, false);
  p.target = g->target;
  try {
    p.stereo = g->Stereo(base_.trace);
  } catch (const Error& e) {
    // With delta/mu the preview stands without it (e.g. a view straight
    // along viewer.up leaves the eyes' horizontal undefined).
    p.stereo_unavailable = e.what();
    return p;
  }
  if (!p.evaluation.box.isEmpty()) p.stereo_box = StereoPlacedBox(*p.stereo, p.deformed.mesh.V);
  return p;
}

Evaluation ArtifactEnergy::Evaluate(const Installation& candidate) const {
  const std::shared_ptr<const Geometry> g = GeometryFor(candidate);
  Preview p;
  EvaluateInto(*g, candidate, p, true);
  return p.evaluation;
}

}  // namespace anamorph::optics
