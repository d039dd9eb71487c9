#pragma once
// The installation file: one JSON document (comments allowed), millimetres,
// describing the viewer, the target sculpture, the optical elements and the
// deformation. See docs/installation.md for every key.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/material.h"
#include "anamorph/optics/optical_element.h"
#include "anamorph/optics/optimize_spec.h"
#include "anamorph/optics/shapes.h"
#include "anamorph/optics/trace_path.h"
#include "anamorph/optics/viewing_zone_options.h"

namespace anamorph::optics {

// {"translate": [x,y,z] mm, "rotate_deg": [rx,ry,rz] (applied x, then y, then z), "scale": s}
struct Placement {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Affine3d WorldFromLocal() const;
};

struct SculptureSpec {
  std::filesystem::path mesh;                       // a mesh file, or
  std::optional<mesh::TorusKnotOptions> torus_knot;  // a generated torus knot
  Placement placement;
};

struct ElementSpec {
  std::string name;
  Material material = Material::kMirror;
  double ior = 1.5;
  std::filesystem::path mesh;      // a mesh file, or
  std::optional<ShapeSpec> shape;  // a built-in shape
  bool analytic = true;            // built-in shapes: trace exactly ("analytic") or as a mesh ("mesh")
  Placement placement;
  // "predicted_mesh": what is traced while `mesh` does not exist yet, e.g. a
  // new piece's dome predicted from its press configuration until the mirror
  // is scanned. Both paths are kept (the file is written back as it was
  // read); `predicted` says that `mesh` was missing when the file was read,
  // so every summary and the studio can say the optic is a prediction.
  std::filesystem::path predicted_mesh;
  bool predicted = false;
  // "measured_mesh": the mirror as polished, measured by deflectometry (the
  // scan corrected by the measured slopes, `anamorph deflect`), traced
  // instead of `mesh` once it exists; `measured` says it did when read.
  std::filesystem::path measured_mesh;
  bool measured = false;
  // The mesh file traced: `measured_mesh` once measured, `predicted_mesh`
  // while predicted, else `mesh`.
  const std::filesystem::path& TracedMesh() const { return measured ? measured_mesh : predicted ? predicted_mesh : mesh; }
};

struct Installation {
  std::filesystem::path file;  // where it was read from
  CameraSpec viewer;           // eye, look_at, up, fov and the render size
  SculptureSpec sculpture;
  std::vector<ElementSpec> optics;
  DeformOptions deformation;
  TraceOptions trace;
  ArtifactOptions artifacts;
  OptimizeSpec optimize;
  ViewingZoneOptions viewing_zone;  // eye positions `sculpt` also verifies from
};

// Reads and checks an installation file; relative paths resolve against its
// folder. Throws anamorph::Error naming the file and key on any problem.
Installation LoadInstallation(const std::filesystem::path& file);
// The same for a document already in memory; `file` names it in messages
// and its folder resolves relative paths.
Installation ParseInstallation(const std::string& text, const std::filesystem::path& file);

// The installation as a JSON document that LoadInstallation reads back to
// the same values; file paths are written relative to `folder` (where the
// document will be saved).
std::string InstallationToJson(const Installation& installation, const std::filesystem::path& folder);

// The target sculpture in its own frame (before its transform); checked.
mesh::TriMesh LoadLocalSculpture(const Installation& installation);

// The target sculpture placed in the world frame.
mesh::TriMesh BuildTargetSculpture(const Installation& installation);

// The optics traced from their "predicted_mesh" (their "mesh" was missing).
std::vector<const ElementSpec*> PredictedOptics(const Installation& installation);

// Every optical element in the world frame, as traced. Also checks that the
// viewer is outside every closed element.
std::vector<OpticalElement> BuildOpticalElements(const Installation& installation);

}  // namespace anamorph::optics
