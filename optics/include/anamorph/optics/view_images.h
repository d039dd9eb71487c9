#pragma once
// PNG pictures of the view buffers, for a person to judge at a glance.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/verification.h"

namespace anamorph::optics {

// Shades each pixel by the target face it names (the same shading in both
// views, so a right deformation gives the same picture); pixels that see an
// optic but no sculpture are tinted blue. `faces` are the buffer's faces.
void WriteViewPng(const std::filesystem::path& path, const mesh::Vertices& target_vertices, const mesh::Faces& faces,
                  const ViewBuffer& view, const Camera& camera);

// Error per pixel: green 0 px, yellow 1 px, red >= 3 px; magenta where only
// one view sees the sculpture.
void WriteErrorPng(const std::filesystem::path& path, const VerificationStats& stats, const ViewBuffer& intended,
                   const ViewBuffer& physical);

// The physical view with artifact pixels painted red (paper Fig. 15) and a
// legend giving the R, O, P counts and E.
void WriteArtifactPng(const std::filesystem::path& path, const mesh::Vertices& target_vertices, const mesh::Faces& faces,
                      const ViewBuffer& physical, const Camera& camera, const ArtifactReport& report);

// The same picture as PNG bytes in memory (for a live preview).
std::vector<unsigned char> EncodeArtifactPng(const mesh::Vertices& target_vertices, const mesh::Faces& faces,
                                             const ViewBuffer& physical, const Camera& camera,
                                             const ArtifactReport& report);

// A side view of the whole installation (paper §4: the editor shows the final
// size): the eye and its line of sight, the optics, the deformed sculpture and
// its bounding box with the size in mm. Horizontal axis: the viewing direction
// projected on the floor; vertical axis: +Z.
// With stereo placement, the target's vertices are drawn too, as dots:
// green inside the realisable volume (placed for both eyes), magenta where
// no position serves both eyes (#V each, as StereoPlacement has them).
struct SideViewStereo {
  const mesh::Vertices& target;
  const std::vector<std::uint8_t>& realisable;
  const std::vector<std::uint8_t>& unserved;
};
// The dots' colours (blue, green, red), also the studio's for the same dots.
constexpr unsigned char kSideViewServedBgr[3] = {0, 170, 0};
constexpr unsigned char kSideViewUnservedBgr[3] = {200, 0, 200};
void WriteSideViewPng(const std::filesystem::path& path, const CameraSpec& viewer,
                      const std::vector<const mesh::TriMesh*>& optics, const mesh::TriMesh& sculpture, int size = 768,
                      const SideViewStereo* stereo = nullptr);

// E (best so far) against iteration, one polyline per search phase, with
// the start and final values written out.
struct EnergyCurve {
  std::string label;                // e.g. "delta, mu"
  std::vector<Eigen::Vector2d> points;  // (iteration, E)
};
void WriteEnergyPlotPng(const std::filesystem::path& path, const std::vector<EnergyCurve>& curves,
                        int width = 640, int height = 400);

// White where the pixel is of `which` class, black elsewhere.
void WriteMaskPng(const std::filesystem::path& path, const ArtifactReport& report, ArtifactClass which);

}  // namespace anamorph::optics
