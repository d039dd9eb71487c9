#pragma once
// `anamorph sculpt`: deform the target of an installation, verify it by
// rendering, and write the results for other programs to take over.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "anamorph/mesh/analyse_edges.h"
#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/folds.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/stereo_placement.h"
#include "anamorph/optics/verification.h"
#include "anamorph/optics/resolve_folds.h"
#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {

struct SculptOptions {
  int width = 0, height = 0;  // verification render size; 0 = the installation's (default 512)
  bool quiet = false;         // no progress on stderr
  // Also render the physical view with POV-Ray (an independent tracer, see
  // povray_check.h) into povray/ and report its agreement in summary.json.
  bool povray = false;
  void Check() const;
};

// Everything `sculpt` computes, in memory.
struct SculptResult {
  Installation installation;             // as used (render size overridden by the options)
  std::unique_ptr<OpticsScene> scene;    // the optical elements in the world frame
  mesh::TriMesh target;                  // world frame
  DeformResult deformed;
  ViewBuffer intended, physical;
  VerificationStats stats;
  ArtifactReport artifacts;
  std::map<std::string, double> timing_s;
  bool povray = false;  // as SculptOptions::povray
  FoldReport folds;     // where the deformed sculpture passes through itself (after resolution)
  // What sliding vertices along their rays resolved (deformation.resolve_folds and there were folds).
  std::optional<FoldResolution> fold_resolution;
  std::optional<StereoPlacement> stereo;  // placement = stereo: where both eyes' rays meet
  mesh::EdgeTopology edges;  // of the deformed sculpture: is it closed, where torn faces left it open
  bool target_closed = false;  // the target is closed: the sculpture should be too
  std::optional<ViewingZone> zone;  // viewing_zone.enabled: the verification from the eyes around the design eye
};

struct SculptSummary {
  std::string json;  // the text of summary.json
  double agreement = 0, error_px_median = 0, error_px_p95 = 0, error_px_max = 0;
  int mapped = 0, unmapped = 0;
};

// Deforms, renders and classifies artifacts. Throws anamorph::Error when no
// vertex is seen through the optics or the eye is inside an element.
SculptResult ComputeSculpt(Installation installation, const SculptOptions& options);

// Writes sculpture.ply, target.ply, optics/<name>.ply, the view PNGs, the
// masks, the side view and summary.json into `dir` (an existing folder).
SculptSummary WriteSculptOutputs(const SculptResult& result, const std::filesystem::path& dir);

// ComputeSculpt + WriteSculptOutputs into out_dir. Everything is first
// written to a staging folder, so a failure leaves out_dir as it was.
SculptSummary RunSculpt(const std::filesystem::path& installation, const std::filesystem::path& out_dir,
                        const SculptOptions& options);

}  // namespace anamorph::optics
