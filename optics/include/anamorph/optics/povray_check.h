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

#include <Eigen/Core>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/optical_element.h"

namespace anamorph::optics {

// How the sculpture glows: one colour per face (its index), or each face
// shaded by the barycentric coordinates of the point seen (corner i of the
// face in pure red, green, blue), which says where on the face a ray lands.
enum class PovrayColouring { kFaceIds, kBarycentric };

struct PovrayOptions {
  std::string program = "povray";  // found on PATH
  PovrayColouring colouring = PovrayColouring::kFaceIds;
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

// What POV-Ray sees of the sculpture in each pixel: the face (as above) and
// the barycentric coordinates of the point on it, of the face's corners in
// the sculpture's order. Two renders, one per colouring, both kept in
// `work_dir` (ids.pov/png, barycentric.pov/png).
struct PovrayView {
  int width = 0, height = 0;
  std::vector<int> face;                     // row-major, -1 = none
  std::vector<Eigen::Vector3f> barycentric;  // per pixel; sums to 1 where face >= 0
};
PovrayView RenderPhysicalViewWithPovray(const Installation& installation, const std::vector<OpticalElement>& optics,
                                        const mesh::TriMesh& sculpture, const CameraSpec& camera,
                                        const std::filesystem::path& work_dir, const PovrayOptions& options = {});

// Where the target point seen in each pixel lands in the image, as
// VerificationStats measures it but from POV-Ray's view: over the pixels
// where both the intended view and `physical` see the sculpture, the distance
// from the pixel's centre to the projection of the target point the face and
// barycentric coordinates name (`physical_faces` index the target's vertices).
struct ImageErrors {
  int both_pixels = 0;
  double median_px = 0, p95_px = 0, max_px = 0;
};
ImageErrors PovrayImageErrors(const std::vector<int>& intended, const PovrayView& physical, const mesh::TriMesh& target,
                              const mesh::Faces& physical_faces, const CameraSpec& camera);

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
