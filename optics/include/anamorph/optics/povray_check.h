#pragma once
// An independent check of the physical view with POV-Ray 3.7, a ray tracer
// that shares no code with ours: the installation's optics (dielectrics with
// their index of refraction, mirrors as perfect reflectors; built-in shapes as
// POV-Ray's own exact primitives, meshes as smooth triangles) and the
// deformed sculpture, each face glowing in a colour that encodes its index,
// seen from the eye with our camera. The face-id image it renders is
// compared with our intended view.
#include <filesystem>
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/optical_element.h"

namespace anamorph::optics {

struct PovrayOptions {
  std::string program = "povray";  // found on PATH
  int max_trace_level = 64;        // interfaces a ray may cross or bounce off (POV-Ray's own limit)
  void Check() const;
};

// The scene as POV-Ray source text. `optics` are the installation's elements
// in the world frame (BuildOpticalElements), `sculpture` the deformed mesh.
std::string PovrayScene(const Installation& installation, const std::vector<OpticalElement>& optics,
                        const mesh::TriMesh& sculpture, const CameraSpec& camera, const PovrayOptions& options = {});

// Renders the scene with POV-Ray in `work_dir` (created; the scene and its
// PNG stay there for a person to look at) and returns the face index seen
// in every pixel (row-major, -1 = none). Throws anamorph::Error when POV-Ray
// is missing or fails, naming the command and its log.
std::vector<int> RenderFaceIdsWithPovray(const std::string& scene, const CameraSpec& camera,
                                         const std::filesystem::path& work_dir, const PovrayOptions& options = {});

// The agreement of a physical face-id image with the intended view, as
// VerificationStats::agreement defines it but from face ids alone: the share
// of the union of both images' sculpture pixels where both see the
// sculpture and the target triangle of the face seen physically falls
// within `tolerance_px` of the pixel's centre in the image. `physical_faces`
// index the target's vertices (a deformed sculpture keeps its target's
// vertices, maybe not all of its faces). No mask: pixels only one image
// covers count against.
double ImageAgreement(const std::vector<int>& intended, const std::vector<int>& physical, const mesh::TriMesh& target,
                      const mesh::Faces& physical_faces, const CameraSpec& camera, double tolerance_px = 1.0);

}  // namespace anamorph::optics
